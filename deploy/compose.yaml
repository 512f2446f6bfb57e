# N kplan replicas behind Envoy, which balances gRPC per request.
#   docker compose -f deploy/compose.yaml up --build --scale kplan=3
#   kplan health --server=localhost:8080
name: kplan
services:
  kplan:
    image: kplan:latest
    build:
      context: ..
      dockerfile: Dockerfile
    environment:
      FLAGS_port: "50051"
      FLAGS_drain_seconds: "10"
    deploy:
      replicas: 3
    expose:
      - "50051"
    stop_grace_period: 15s
    # The image's HEALTHCHECK (kplan health) applies.
  envoy:
    image: envoyproxy/envoy:v1.27-latest
    command: ["envoy", "-c", "/etc/envoy/envoy.yaml"]
    volumes:
      - ./envoy/envoy.yaml:/etc/envoy/envoy.yaml:ro
    ports:
      - "8080:8080"   # gRPC (HTTP/2), balanced over the replicas
      - "9901:9901"   # Envoy admin
    depends_on:
      kplan:
        condition: service_healthy
