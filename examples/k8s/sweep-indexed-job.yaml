# A sharded sweep as a Kubernetes Indexed Job: pod i runs shard i+1 of M (JOB_COMPLETION_INDEX is
# set by Kubernetes for Indexed Jobs). Shards write to a shared volume; merge them afterwards with
#   stringnet merge /sweeps/demo/shard-1 ... /sweeps/demo/shard-8 --report --out /sweeps/demo/merged
# A failed pod is retried and resumes its shard (--resume) without repeating an episode.
apiVersion: batch/v1
kind: Job
metadata:
  name: stringnet-sweep
spec:
  completionMode: Indexed
  completions: 8          # M shards
  parallelism: 8
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: ghcr.io/example/stringnet:latest   # any image with the stringnet binary
          command: ["/bin/sh", "-c"]
          args:
            - >-
              stringnet sweep default --episodes 10000 --seed 1
              --shard $((JOB_COMPLETION_INDEX + 1))/8 --jobs 2 --resume
              --out /sweeps/demo/shard-$((JOB_COMPLETION_INDEX + 1))
          resources:
            requests: { cpu: "2", memory: 512Mi }
            limits: { cpu: "2", memory: 1Gi }
          volumeMounts:
            - { name: sweeps, mountPath: /sweeps }
      volumes:
        - name: sweeps
          persistentVolumeClaim:
            claimName: stringnet-sweeps   # ReadWriteMany
