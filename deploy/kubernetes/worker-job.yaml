# Workers as a Kubernetes Job: pods exit when the coordinator has no unfinished case
# (--exit-when-idle), so the Job completes with the campaign.
#   kubectl apply -f deploy/kubernetes/worker-job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: moorfarm-workers
spec:
  parallelism: 16
  completions: 16
  backoffLimit: 4
  template:
    spec:
      restartPolicy: OnFailure
      # The image's numeric user; fsGroup makes the volumes writable by it.
      securityContext: { runAsNonRoot: true, runAsUser: 10001, runAsGroup: 10001, fsGroup: 10001 }
      containers:
        - name: worker
          image: moorfarm:latest
          args: ["worker", "--exit-when-idle", "--log-json"]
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
