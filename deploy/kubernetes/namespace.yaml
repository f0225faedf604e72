apiVersion: v1
kind: Namespace
metadata:
  name: demcal
  labels:
    app.kubernetes.io/part-of: demcal
    # Everything here runs non-root with a read-only root filesystem.
    pod-security.kubernetes.io/enforce: restricted
