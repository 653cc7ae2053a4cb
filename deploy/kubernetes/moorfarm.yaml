# moorfarm on Kubernetes: one coordinator (StatefulSet with a persistent volume for the
# SQLite database and the traces) and a scalable Deployment of workers.
#   kubectl create secret generic moorfarm-tokens \
#     --from-literal=worker=$(openssl rand -hex 24) --from-literal=admin=$(openssl rand -hex 24)
#   kubectl apply -f deploy/kubernetes/moorfarm.yaml
#   kubectl scale deployment/moorfarm-worker --replicas=20
# For a run-to-completion alternative to the Deployment see worker-job.yaml.
apiVersion: v1
kind: Service
metadata:
  name: moorfarm-coordinator
spec:
  selector: { app: moorfarm-coordinator }
  ports:
    - { name: http, port: 8080, targetPort: 8080 }
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: moorfarm-coordinator
spec:
  serviceName: moorfarm-coordinator
  replicas: 1            # one writer: SQLite lives on the volume
  selector:
    matchLabels: { app: moorfarm-coordinator }
  template:
    metadata:
      labels: { app: moorfarm-coordinator }
    spec:
      terminationGracePeriodSeconds: 30
      # The image's numeric user; fsGroup makes the volumes writable by it.
      securityContext: { runAsNonRoot: true, runAsUser: 10001, runAsGroup: 10001, fsGroup: 10001 }
      containers:
        - name: coordinator
          image: moorfarm:latest
          args: ["coordinator", "serve", "--listen", "0.0.0.0:8080", "--log-json"]
          env:
            - { name: MOORFARM_DB, value: /data/moorfarm.db }
            - { name: MOORFARM_DATA_DIR, value: /data/traces }
            - name: MOORFARM_WORKER_TOKEN
              valueFrom: { secretKeyRef: { name: moorfarm-tokens, key: worker } }
            - name: MOORFARM_ADMIN_TOKEN
              valueFrom: { secretKeyRef: { name: moorfarm-tokens, key: admin } }
          ports:
            - { containerPort: 8080, name: http }
          readinessProbe:
            httpGet: { path: /healthz, port: http }
          livenessProbe:
            httpGet: { path: /healthz, port: http }
            periodSeconds: 20
          resources:
            requests: { cpu: "1", memory: 1Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
  volumeClaimTemplates:
    - metadata:
        name: data
      spec:
        accessModes: ["ReadWriteOnce"]
        resources:
          requests: { storage: 20Gi }   # 1,100 full-size traces are 0.7 GB
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: moorfarm-worker
spec:
  replicas: 4
  selector:
    matchLabels: { app: moorfarm-worker }
  template:
    metadata:
      labels: { app: moorfarm-worker }
    spec:
      terminationGracePeriodSeconds: 20   # SIGTERM releases the leases in flight
      # The image's numeric user; fsGroup makes the volumes writable by it.
      securityContext: { runAsNonRoot: true, runAsUser: 10001, runAsGroup: 10001, fsGroup: 10001 }
      containers:
        - name: worker
          image: moorfarm:latest
          args: ["worker", "--log-json"]
          env:
            - { name: MOORFARM_JOIN, value: "http://moorfarm-coordinator:8080" }
            - name: MOORFARM_WORKER_TOKEN
              valueFrom: { secretKeyRef: { name: moorfarm-tokens, key: worker } }
            - { name: MOORFARM_CACHE_DIR, value: /cache }
          resources:
            requests: { cpu: "2", memory: 1Gi }
          volumeMounts:
            - { name: cache, mountPath: /cache }
      volumes:
        - name: cache
          emptyDir: {}
