# kplan over TLS: the base (deploy/k8s) plus the server certificate from the
# Secret kplan-tls (create it first; docs/deploy.md shows how) and probes
# that speak TLS.
#
#   kubectl apply -k deploy/k8s-tls
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - ../k8s
patches:
  - path: deployment-tls.yaml
