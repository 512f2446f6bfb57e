# Serves TLS with the certificate of the Secret kplan-tls (keys tls.crt,
# tls.key, ca.crt). Native gRPC probes cannot speak TLS, so the probes run
# `kplan health` over TLS inside the container instead.
#
# Mutual TLS: add --tls_client_ca_file=/etc/kplan/tls/ca.crt to args, put a
# client certificate for the probes in the Secret (probe.crt, probe.key) and
# add --tls_cert_file=/etc/kplan/tls/probe.crt
# --tls_key_file=/etc/kplan/tls/probe.key to each probe's command.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: kplan
spec:
  template:
    spec:
      securityContext:
        # The Secret's files are group-readable by the server's group.
        fsGroup: 10001
      volumes:
        - name: tls
          secret:
            secretName: kplan-tls
            defaultMode: 0440
      containers:
        - name: kplan
          # Arguments, after the image's entrypoint (they win over FLAGS_*).
          args:
            - --tls_cert_file=/etc/kplan/tls/tls.crt
            - --tls_key_file=/etc/kplan/tls/tls.key
          volumeMounts:
            - name: tls
              mountPath: /etc/kplan/tls
              readOnly: true
          # The certificate is for the Service's names, not 127.0.0.1:
          # --tls_server_name says which name to check.
          readinessProbe:
            grpc: null
            exec:
              command: ["kplan", "health", "--server=127.0.0.1:50051",
                        "--tls_ca_file=/etc/kplan/tls/ca.crt",
                        "--tls_server_name=kplan", "--timeout_ms=3000"]
            timeoutSeconds: 4
          livenessProbe:
            grpc: null
            exec:
              command: ["kplan", "health", "--server=127.0.0.1:50051",
                        "--tls_ca_file=/etc/kplan/tls/ca.crt",
                        "--tls_server_name=kplan", "--timeout_ms=3000"]
            timeoutSeconds: 4
          startupProbe:
            grpc: null
            exec:
              command: ["kplan", "health", "--server=127.0.0.1:50051",
                        "--tls_ca_file=/etc/kplan/tls/ca.crt",
                        "--tls_server_name=kplan", "--timeout_ms=3000"]
            timeoutSeconds: 4
