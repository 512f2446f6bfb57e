# One virtual IP; connection-level balancing only (one HTTP/2 connection
# sticks to one pod). Use the headless Service or Envoy for per-request
# balancing.
apiVersion: v1
kind: Service
metadata:
  name: kplan
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: kubernetes.io/h2c
