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
        # With the container's settings, what the "restricted" Pod Security
        # Standard asks for.
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: kplan-ctm
          image: kplan
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: kplan-ctm-build
          command: ["/bin/sh", "-c"]
          # kplan-ctm merge holds every table it is given in memory, so the
          # shards are merged 8 at a time into /data/merge/, those parts
          # likewise, and so on: memory stays at 9 tables whatever SHARDS
          # is, and the result is the same file as one merge of all.
          # (Backticks and expr rather than $(...): the kubelet reads
          # $(NAME) in args as a variable reference.)
          args:
            - |
              set -eu
              set --
              i=0
              while [ "$i" -lt "$SHARDS" ]; do
                f="/data/shards/shard-$i.kctm"
                if [ ! -f "$f" ]; then
                  echo "$f is missing: wait for job/kplan-ctm-shards to complete" >&2
                  exit 1
                fi
                set -- "$@" "$f"
                i=`expr "$i" + 1`
              done
              rm -rf /data/merge
              level=1
              while [ "$#" -gt 8 ]; do
                mkdir -p "/data/merge/$level"
                parts=""
                k=0
                while [ "$#" -gt 0 ]; do
                  group=""
                  n=0
                  while [ "$#" -gt 0 ] && [ "$n" -lt 8 ]; do
                    group="$group $1"
                    shift
                    n=`expr "$n" + 1`
                  done
                  kplan-ctm merge $group --out "/data/merge/$level/part-$k.kctm" > /dev/null
                  parts="$parts /data/merge/$level/part-$k.kctm"
                  k=`expr "$k" + 1`
                done
                set -- $parts
                level=`expr "$level" + 1`
              done
              kplan-ctm merge "$@" --out /data/table.kctm
              rm -rf /data/merge
              kplan-ctm info /data/table.kctm
          volumeMounts:
            - name: data
              mountPath: /data
          # 9 tables of dense counts at once (docs/ctm-build.md).
          resources:
            requests:
              cpu: "1"
              memory: "512Mi"
            limits:
              cpu: "1"
              memory: "512Mi"
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: kplan-ctm-data
