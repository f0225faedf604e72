# demcal workers: any number of identical pods that claim runs from the server over HTTP, one
# run at a time each, on all the threads of their CPU limit. Scale with
#   kubectl -n demcal scale deployment/demcal-worker --replicas=N
# (or an autoscaler on the server's demcal_jobs{state="queued"} metric).
#
# Stopping a pod is safe at any moment. On SIGTERM a worker stops claiming, lets its trial finish
# for up to --grace seconds and otherwise gives the run back, which the server queues again at
# once. A pod killed without warning (node loss, OOM, spot reclaim) loses its lease after 60 s by
# default and another worker redoes the run; anything the lost one still sends is refused.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: demcal-worker
  labels:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: worker
spec:
  replicas: 4
  selector:
    matchLabels:
      app.kubernetes.io/name: demcal
      app.kubernetes.io/component: worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: demcal
        app.kubernetes.io/component: worker
    spec:
      enableServiceLinks: false
      automountServiceAccountToken: false
      # Longer than --grace (60) plus the time to cancel the trial and release the run (≈ 20 s).
      terminationGracePeriodSeconds: 120
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      # Spread the workers over nodes where possible: a trial uses every thread it is given, so
      # two workers on one node mostly compete for its cores and memory bandwidth.
      affinity:
        podAntiAffinity:
          preferredDuringSchedulingIgnoredDuringExecution:
            - weight: 100
              podAffinityTerm:
                topologyKey: kubernetes.io/hostname
                labelSelector:
                  matchLabels:
                    app.kubernetes.io/name: demcal
                    app.kubernetes.io/component: worker
      containers:
        - name: worker
          image: ghcr.io/demcal/demcal:latest # built from deploy/Dockerfile
          imagePullPolicy: IfNotPresent
          env:
            - name: DEMCAL_TOKEN
              valueFrom:
                secretKeyRef:
                  name: demcal-worker-token
                  key: token
            # The CPU limit in whole cores (rounded up), so the thread count follows the limit.
            - name: DEMCAL_THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: worker
                  resource: limits.cpu
                  divisor: "1"
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
          args:
            - worker
            - --server
            - http://demcal:8080
            - --threads
            - $(DEMCAL_THREADS)
            - --name
            - $(POD_NAME)
            - --work-dir
            - /work
            - --grace
            - "60"
          # Requests equal to limits (Guaranteed QoS): with the static CPU manager the worker gets
          # whole cores to itself. Memory depends on the preset: measure one trial and size from
          # that (`paper` runs need far more than `quick` ones).
          resources:
            requests:
              cpu: "4"
              memory: 4Gi
            limits:
              cpu: "4"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: work
              mountPath: /work
            - name: tmp
              mountPath: /tmp
      volumes:
        # The trials' outputs; each run's folder is deleted once uploaded.
        - name: work
          emptyDir:
            sizeLimit: 10Gi
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
