# Envoy as a gRPC (HTTP/2) load balancer in front of the kplan replicas:
# per-request round robin over every address the "kplan" DNS name returns,
# with gRPC health checks (grpc.health.v1) ejecting replicas that fail.
admin:
  address:
    socket_address: { address: 0.0.0.0, port_value: 9901 }
static_resources:
  listeners:
    - name: grpc
      address:
        socket_address: { address: 0.0.0.0, port_value: 8080 }
      filter_chains:
        - filters:
            - name: envoy.filters.network.http_connection_manager
              typed_config:
                "@type": type.googleapis.com/envoy.extensions.filters.network.http_connection_manager.v3.HttpConnectionManager
                stat_prefix: grpc
                codec_type: AUTO
                route_config:
                  name: kplan
                  virtual_hosts:
                    - name: kplan
                      domains: ["*"]
                      routes:
                        - match: { prefix: "/" }
                          route:
                            cluster: kplan
                            # Streams (COPS) may run long; callers set
                            # deadlines.
                            timeout: 0s
                http_filters:
                  - name: envoy.filters.http.router
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.router.v3.Router
  clusters:
    - name: kplan
      type: STRICT_DNS
      lb_policy: ROUND_ROBIN
      dns_refresh_rate: 5s
      typed_extension_protocol_options:
        envoy.extensions.upstreams.http.v3.HttpProtocolOptions:
          "@type": type.googleapis.com/envoy.extensions.upstreams.http.v3.HttpProtocolOptions
          explicit_http_config:
            http2_protocol_options: {}
      health_checks:
        - timeout: 2s
          interval: 5s
          unhealthy_threshold: 2
          healthy_threshold: 1
          grpc_health_check: {}
      load_assignment:
        cluster_name: kplan
        endpoints:
          - lb_endpoints:
              - endpoint:
                  address:
                    socket_address: { address: kplan, port_value: 50051 }
