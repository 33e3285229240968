# A GTRS Bench run as a Kubernetes indexed Job: 8 shards on 8 pods, each
# reading its shard from JOB_COMPLETION_INDEX, all writing to one shared
# volume; then the merge Job. The image holds the built project at
# /gtrs-bench (its README's build); the claim `gtrs-results` is shared
# (ReadWriteMany).
#   kubectl apply -f docs/distributed/k8s_indexed_job.yaml
#   kubectl wait --for=condition=complete job/gtrs-run --timeout=24h
#   kubectl apply -f - <<< "$(sed -n '/^# merge/,$p' docs/distributed/k8s_indexed_job.yaml)"
apiVersion: batch/v1
kind: Job
metadata:
  name: gtrs-run
spec:
  completions: 8
  parallelism: 8
  completionMode: Indexed
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: gtrs-bench:latest
          workingDir: /gtrs-bench
          resources:
            requests: {cpu: "4", memory: 8Gi}
          command: ["/bin/sh", "-c"]
          args:
            - >-
              build/bench/gtrs-bench run --suite scenarios/suites/default.json
              --planner pdm-closed --jobs 4 --no-progress --no-db
              --cache-dir /results/state_cache
              --shard ${JOB_COMPLETION_INDEX}/8 --out /results/shards/shard_${JOB_COMPLETION_INDEX}
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: gtrs-results}
---
# merge: run once gtrs-run has completed
apiVersion: batch/v1
kind: Job
metadata:
  name: gtrs-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: gtrs-bench:latest
          workingDir: /gtrs-bench
          command: ["/bin/sh", "-c"]
          args:
            - >-
              build/bench/gtrs-bench merge /results/shards/shard_0 /results/shards/shard_1
              /results/shards/shard_2 /results/shards/shard_3 /results/shards/shard_4
              /results/shards/shard_5 /results/shards/shard_6 /results/shards/shard_7
              --out /results/merged
          volumeMounts:
            - {name: results, mountPath: /results}
      volumes:
        - name: results
          persistentVolumeClaim: {claimName: gtrs-results}
