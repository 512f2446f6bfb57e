# Server flags, as the FLAGS_<name> environment variables kplan-server reads
# (--tryfromenv in the image's entrypoint).
apiVersion: v1
kind: ConfigMap
metadata:
  name: kplan-flags
data:
  FLAGS_port: "50051"
  FLAGS_metrics_port: "9464"
  FLAGS_max_concurrent_searches: "4"
  # Memory: the server's bound (1.8 GiB) holds 4 searches x 256 MiB +
  # caches (128 + 256 MiB) + kept search chunks (256 MiB); with the tables
  # (~60 MiB) it stays below the container's 2Gi limit, so a request is
  # refused or stops on its budget before the pod is OOM-killed. (Unset, the
  # bound would be 3/4 of the cgroup limit: 1.5 GiB, room for 3 searches.)
  # The tables are the image's /usr/local/share/kplan/ctm, which the server
  # finds next to its binary: no FLAGS_ctm_dir.
  FLAGS_max_server_memory_bytes: "1932735283"
  FLAGS_max_memory_bytes: "268435456"
  FLAGS_dp_cache_bytes: "134217728"
  FLAGS_complexity_cache_bytes: "268435456"
  FLAGS_arena_pool_bytes: "268435456"
  # All of the pool is faulted in at start-up (inside the memory request),
  # so the pod's first search is as fast as later ones.
  FLAGS_arena_prefault_bytes: "268435456"
  FLAGS_log_level: "info"
  # In-flight requests get this long after SIGTERM; keep it below
  # terminationGracePeriodSeconds minus the preStop delay.
  FLAGS_drain_seconds: "20"
  FLAGS_max_batch_sequences: "10000"
  FLAGS_max_sequence_length: "100000"
  FLAGS_max_message_bytes: "16777216"
