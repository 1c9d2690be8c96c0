# usvt-launch: deploy/pipeline-lockstep.yaml with DDS Security on. Every stage joins with its own identity's
# Cyclone configuration from deploy/security/make-pki (security_dir: that tool's --out, or --uri-dir once
# installed); the launcher itself gets the launch identity through its own --dds-config.
#   usvt-launch deploy/pipeline-lockstep-secure.yaml --dds-config DIR/launch/cyclonedds.xml --exit-when track \
#     --var security_dir=DIR --var dataset=DATASET --var seq=NAME --var out=FILE
launch:
  order: [sync, detect, cluster, track, ingest]
  defaults: [tracker=bytetrack, rcm=on, detector=file, out=tracks.txt, security_dir=/etc/usvt/security]
  common_args: [--domain, "{domain}", --log-level, "{log_level}", --lockstep]
  stop_timeout_s: 10
  max_restarts: 0
  health_period_s: 0
  stages:
    sync:
      command: [usvt-sync, --dds-config, "{security_dir}/sync/cyclonedds.xml", --config, "{config_dir}/sync.yaml",
                --dataset, "{dataset}"]
    detect:
      command: [usvt-detect, --dds-config, "{security_dir}/detect/cyclonedds.xml", --config,
                "{config_dir}/detect.yaml", --dataset, "{dataset}", --backend, "{detector}"]
    cluster:
      command: [usvt-cluster, --dds-config, "{security_dir}/cluster/cyclonedds.xml", --config,
                "{config_dir}/cluster.yaml"]
    track:
      command: [usvt-track, --dds-config, "{security_dir}/track/cyclonedds.xml", --config,
                "{config_dir}/track.yaml", --tracker, "{tracker}", --rcm, "{rcm}", --out, "{out}",
                --state-file, "{out}.state", --run-id, "{run_id}", --exit-after-sequence]
    ingest:
      command: [usvt-ingest, --dds-config, "{security_dir}/ingest/cyclonedds.xml", --config,
                "{config_dir}/ingest.yaml", --dataset, "{dataset}", --seq, "{seq}", --eos-readers, "2", --quiet]
      restart: never
