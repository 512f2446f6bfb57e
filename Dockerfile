# kplan-server image: a Release build on debian:bookworm, run from
# debian:bookworm-slim with only the runtime libraries, as a non-root user.
#
#   docker build -t kplan:latest .
#   docker run -p 50051:50051 kplan:latest [--flag=value ...]
#
# Server flags come from arguments, or from FLAGS_<name> environment
# variables (e.g. -e FLAGS_log_level=debug); arguments win.

FROM debian:bookworm AS builder
WORKDIR /src
COPY tools/install-deps.sh tools/install-deps.sh
RUN ./tools/install-deps.sh build-only && rm -rf /var/lib/apt/lists/*
COPY . .
# The install step's "runtime" component (kplan-server, kplan and the
# shipped tables) and its "tools" component (kplan-ctm, which the sharded
# table build in deploy/k8s/ctm-build runs from this image, and
# kplan-mapgen, which makes maps to plan on), staged in
# /stage: bin/ and share/kplan/ctm/.
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release \
      -DKPLAN_BUILD_TESTS=OFF -DKPLAN_BUILD_BENCH=OFF \
 && cmake --build /build -j "$(nproc)" --target kplan-server kplan kplan-ctm \
      kplan-mapgen \
 && cmake --install /build --prefix /stage --component runtime --strip \
 && cmake --install /build --prefix /stage --component tools --strip

FROM debian:bookworm-slim
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libspdlog1.10 \
      libfmt9 libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin kplan
# /usr/local/bin/kplan-server finds its tables in /usr/local/share/kplan/ctm
# (next to its own folder), so no --ctm_dir is needed.
COPY --from=builder /stage/ /usr/local/
USER 10001
ENV FLAGS_host=0.0.0.0 FLAGS_port=50051 FLAGS_metrics_port=9464
# gRPC, and Prometheus metrics (GET /metrics).
EXPOSE 50051 9464
HEALTHCHECK --interval=10s --timeout=5s --start-period=15s --retries=3 \
  CMD kplan health --server=127.0.0.1:${FLAGS_port} --timeout_ms=3000 || exit 1
ENTRYPOINT ["kplan-server", "--tryfromenv=host,port,metrics_port,ctm_dir,ctm_tables,allow_no_tables,max_batch_sequences,max_sequence_length,max_message_bytes,max_automaton_size,max_results,max_nodes,max_memory_bytes,max_server_memory_bytes,max_response_bytes,max_concurrent_searches,dp_cache_bytes,complexity_cache_bytes,arena_pool_bytes,arena_prefault_bytes,arena_pool_release_seconds,mmap_threshold_bytes,drain_seconds,reuse_port,tls_cert_file,tls_key_file,tls_client_ca_file,log_level"]
