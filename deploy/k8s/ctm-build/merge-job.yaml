# Merges the SHARDS shard tables into /data/table.kctm. Created suspended:
# start it once job/kplan-ctm-shards is complete (docs/ctm-build.md):
#
#   kubectl wait --for=condition=complete --timeout=-1s job/kplan-ctm-shards
#   kubectl patch job/kplan-ctm-merge --type=merge -p '{"spec":{"suspend":false}}'
#
# It refuses to run with a shard missing, and kplan-ctm merge refuses shards
# of other builds (another machine space, step limit or length, or
# overlapping samples).
apiVersion: batch/v1
kind: Job
metadata:
  name: kplan-ctm-merge
  labels:
    app.kubernetes.io/name: kplan
    app.kubernetes.io/component: ctm-merge
spec:
  suspend: true
  backoffLimit: 2
  template:
    metadata:
      labels:
        app.kubernetes.io/name: kplan
        app.kubernetes.io/component: ctm-merge
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        fsGroupChangePolicy: OnRootMismatch
      containers:
        - name: kplan-ctm
          image: kplan
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: kplan-ctm-build
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              shards=""
              i=0
              while [ "$i" -lt "$SHARDS" ]; do
                f="/data/shards/shard-$i.kctm"
                if [ ! -f "$f" ]; then
                  echo "$f is missing: wait for job/kplan-ctm-shards to complete" >&2
                  exit 1
                fi
                shards="$shards $f"
                i=`expr "$i" + 1`
              done
              kplan-ctm merge $shards --out /data/table.kctm
              kplan-ctm info /data/table.kctm
          volumeMounts:
            - name: data
              mountPath: /data
          resources:
            requests:
              cpu: "1"
              memory: "256Mi"
            limits:
              cpu: "1"
              memory: "256Mi"
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: kplan-ctm-data
