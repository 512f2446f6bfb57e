# Sharded CTM table build (docs/ctm-build.md), a batch job apart from the
# service: kubectl apply -k deploy/k8s/ctm-build
# Edit params.env (the build) and the image below (the server's image,
# which holds kplan-ctm); nothing else needs changing.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - pvc.yaml
  - shards-job.yaml
  - merge-job.yaml
configMapGenerator:
  - name: kplan-ctm-build
    envs:
      - params.env
    options:
      labels:
        app.kubernetes.io/name: kplan
        app.kubernetes.io/component: ctm-build
# The shard Job's completions and parallelism from params.env.
replacements:
  - source:
      kind: ConfigMap
      name: kplan-ctm-build
      fieldPath: data.SHARDS
    targets:
      - select:
          kind: Job
          name: kplan-ctm-shards
        fieldPaths:
          - spec.completions
  - source:
      kind: ConfigMap
      name: kplan-ctm-build
      fieldPath: data.PARALLELISM
    targets:
      - select:
          kind: Job
          name: kplan-ctm-shards
        fieldPaths:
          - spec.parallelism
images:
  - name: kplan
    newName: kplan
    newTag: latest
