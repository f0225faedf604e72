# The demcal server: the REST API, the job queue and the analysis, over one SQLite database.
#
# Exactly one replica. SQLite has a single writer and the database is a file on the pod's
# volume, so a second server (or a surge pod during an update) would be a second writer of the
# same file. A StatefulSet with replicas: 1 stops the old pod before it starts the new one, and
# the ReadWriteOnce claim keeps the volume on one node. Use block storage (a cloud disk, Ceph
# RBD, a local volume): SQLite's locking is not safe on NFS or other network filesystems.
apiVersion: v1
kind: Service
metadata:
  name: demcal
  labels:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: server
spec:
  selector:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 8080
      targetPort: http
---
# The StatefulSet's governing (headless) service.
apiVersion: v1
kind: Service
metadata:
  name: demcal-headless
  labels:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: server
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: server
  ports:
    - name: http
      port: 8080
      targetPort: http
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: demcal
  labels:
    app.kubernetes.io/name: demcal
    app.kubernetes.io/component: server
spec:
  replicas: 1 # never more: see above
  serviceName: demcal-headless
  selector:
    matchLabels:
      app.kubernetes.io/name: demcal
      app.kubernetes.io/component: server
  updateStrategy:
    type: RollingUpdate
  # Keep the database when the StatefulSet is deleted or scaled to 0.
  persistentVolumeClaimRetentionPolicy:
    whenDeleted: Retain
    whenScaled: Retain
  template:
    metadata:
      labels:
        app.kubernetes.io/name: demcal
        app.kubernetes.io/component: server
      annotations:
        # For a Prometheus that discovers pods by annotation. /metrics needs no token. With the
        # Prometheus Operator, use a PodMonitor on port "http", path /metrics, instead.
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # The Service is named demcal, so Kubernetes would otherwise inject DEMCAL_* variables.
      enableServiceLinks: false
      automountServiceAccountToken: false
      # The server finishes its requests on SIGTERM and closes the database.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001 # makes the volume writable by the server
        fsGroupChangePolicy: OnRootMismatch
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: server
          image: ghcr.io/demcal/demcal:latest # built from deploy/Dockerfile
          imagePullPolicy: IfNotPresent
          args:
            - server
            - --db
            - /data/demcal.sqlite
            - --listen
            - 0.0.0.0:8080
            # Queue terms, defaults shown:
            # - --lease
            # - "60"
            # - --max-attempts
            # - "3"
          ports:
            - name: http
              containerPort: 8080
          # /healthz answers 200 "ok" when the database answers.
          startupProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 2
            failureThreshold: 60 # up to 2 min for migrations on a large database
          readinessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 6
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: data
              mountPath: /data
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
  volumeClaimTemplates:
    - metadata:
        name: data
        labels:
          app.kubernetes.io/name: demcal
          app.kubernetes.io/component: server
      spec:
        accessModes: ["ReadWriteOnce"]
        # storageClassName: a block-storage class; not NFS.
        resources:
          requests:
            storage: 20Gi # the database holds the runs' uploaded files too
