# DNS returns every ready pod: clients balance per request with
#   dns:///kplan-headless.<namespace>.svc.cluster.local:50051 + round_robin.
apiVersion: v1
kind: Service
metadata:
  name: kplan-headless
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      appProtocol: kubernetes.io/h2c
