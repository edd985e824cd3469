# `intentsim generate` as a Kubernetes Indexed Job: completion index I (0-based,
# JOB_COMPLETION_INDEX) writes shard K = I + 1 of N (`generate --shard` is 1-based) into its own
# folder /data/<set>/shard-K-of-N of a shared volume; the Job `intentsim-verify` (apply it once
# this one has completed) checks that the N folders hold the complete set. N must equal
# `completions`; `parallelism` is how many shards run at once. The image is one with intentsim on
# PATH (built from this repository; none is published). See docs/cluster.md.
#
#   kubectl apply -f scripts/k8s/generate-job.yaml
#   kubectl wait --for=condition=complete job/intentsim-generate --timeout=24h
#   kubectl apply -f scripts/k8s/verify-job.yaml && kubectl logs -f job/intentsim-verify
apiVersion: batch/v1
kind: Job
metadata:
  name: intentsim-generate
spec:
  completionMode: Indexed
  completions: 8        # N shards
  parallelism: 4        # shards running at once
  backoffLimit: 16      # a failed shard is retried; a rerun completes its recordings
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: generate
          image: intentsim:latest
          env:
            - name: SHARDS
              value: "8"  # = completions
            - name: SET
              value: "mogaze-seed-1"
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              K=$((JOB_COMPLETION_INDEX + 1))
              exec intentsim generate --out "/data/$SET/shard-$K-of-$SHARDS" \
                --shard "$K/$SHARDS" --threads 2 --seed 1
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {memory: 2Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: intentsim-data  # ReadWriteMany, ~2.9 GB per MoGaze-sized set
