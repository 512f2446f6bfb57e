# One pod per shard: index I of the Indexed Job builds the I-th of SHARDS
# contiguous parts of the sample (kplan-ctm build --shard I/SHARDS, one
# thread) into /data/shards/shard-I.kctm, checkpointing to
# /data/shards/shard-I.ckpt.kctm. A pod that is preempted, evicted or
# deleted gets SIGTERM, writes its checkpoint and exits 75; the index is
# started again and continues from the checkpoint. completions and
# parallelism come from SHARDS and PARALLELISM in params.env.
apiVersion: batch/v1
kind: Job
metadata:
  name: kplan-ctm-shards
  labels:
    app.kubernetes.io/name: kplan
    app.kubernetes.io/component: ctm-build
spec:
  completionMode: Indexed
  completions: 8    # SHARDS (params.env)
  parallelism: 4    # PARALLELISM (params.env)
  # Failures that count (errors, out of memory) are retried per index; one
  # index failing for good does not stop the others, and the Job ends
  # Failed with .status.failedIndexes once they are done.
  backoffLimitPerIndex: 3
  # A replacement pod starts only once the pod it replaces has stopped, so
  # it reads the checkpoint that pod wrote (the only value allowed with a
  # podFailurePolicy; set to say so).
  podReplacementPolicy: Failed
  podFailurePolicy:
    rules:
      # Preempted, evicted, drained node: retry, and do not count it.
      - action: Ignore
        onPodConditions:
          - type: DisruptionTarget
      # 75: stopped with a checkpoint written (SIGTERM, e.g. a plain
      # `kubectl delete pod`): run again to continue, not counted.
      - action: Ignore
        onExitCodes:
          containerName: kplan-ctm
          operator: In
          values: [75]
      # 2: bad usage (parameters, or /data/shards holds another build):
      # the same command would fail again.
      - action: FailIndex
        onExitCodes:
          containerName: kplan-ctm
          operator: In
          values: [2]
  template:
    metadata:
      labels:
        app.kubernetes.io/name: kplan
        app.kubernetes.io/component: ctm-build
    spec:
      restartPolicy: Never   # podFailurePolicy needs it
      # Time to finish the running chunk and write the checkpoint.
      terminationGracePeriodSeconds: 60
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        # Makes the volume writable by uid 10001 where the driver supports it.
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
          # JOB_COMPLETION_INDEX is set by the Job controller. /data/shards
          # holds one build: build.txt records its parameters (written
          # whole by a rename, the same by every pod of the build), and a
          # pod of another build stops with status 2. A shard whose table
          # exists is done (tables are written whole too: temporary file,
          # then rename), so a rerun of the Job only runs what is left.
          # (Backticks rather than $(...): the kubelet reads $(NAME) in
          # args as a variable reference.)
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              i="$JOB_COMPLETION_INDEX"
              out="/data/shards/shard-$i.kctm"
              build="kplan-ctm build --states $STATES --symbols $SYMBOLS --samples $SAMPLES --first_sample $FIRST_SAMPLE --seed $SEED --max_steps $MAX_STEPS --max_length $MAX_LENGTH --threads 1 --shard I/$SHARDS"
              mkdir -p /data/shards
              if [ ! -f /data/shards/build.txt ]; then
                echo "$build" > "/data/shards/build.txt.$i"
                mv "/data/shards/build.txt.$i" /data/shards/build.txt
              fi
              if [ "`cat /data/shards/build.txt`" != "$build" ]; then
                echo "/data/shards holds the shards of another build:" >&2
                cat /data/shards/build.txt >&2
                echo "move them away, or use another volume (docs/ctm-build.md)" >&2
                exit 2
              fi
              if [ -f "$out" ]; then
                echo "shard $i/$SHARDS: $out is done"
                exit 0
              fi
              exec kplan-ctm build \
                --states "$STATES" --symbols "$SYMBOLS" \
                --samples "$SAMPLES" --first_sample "$FIRST_SAMPLE" \
                --seed "$SEED" --max_steps "$MAX_STEPS" \
                --max_length "$MAX_LENGTH" --threads 1 \
                --shard "$i/$SHARDS" \
                --checkpoint "/data/shards/shard-$i.ckpt.kctm" \
                --checkpoint_interval "$CHECKPOINT_INTERVAL" \
                --out "$out"
          volumeMounts:
            - name: data
              mountPath: /data
          # One thread per pod (--threads 1). Memory: the dense counts of
          # one thread, measured in docs/ctm-build.md; requests equal to
          # limits make the pods Guaranteed, the last to be evicted.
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
