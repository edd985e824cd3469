# Checks the N shard folders that scripts/k8s/generate-job.yaml wrote (`intentsim generate
# --verify`): fails, naming each missing shard, recording or file and each manifest of other
# parameters, unless they hold the complete set. SHARDS and SET as in generate-job.yaml.
apiVersion: batch/v1
kind: Job
metadata:
  name: intentsim-verify
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: verify
          image: intentsim:latest
          env:
            - {name: SHARDS, value: "8"}
            - {name: SET, value: "mogaze-seed-1"}
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              dirs=""
              K=1
              while [ "$K" -le "$SHARDS" ]; do
                dirs="$dirs /data/$SET/shard-$K-of-$SHARDS"
                K=$((K + 1))
              done
              exec intentsim generate --verify $dirs
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: intentsim-data
