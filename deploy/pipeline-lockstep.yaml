# usvt-launch: the five stage processes replaying one sequence in lockstep (the pipeline paces the replay, the
# same samples in the same order every run); the tracker exits after the sequence, so use --exit-when track.
# Flow control: ingest keeps at most {flow_window} camera frames in flight beyond the tracker's last output.
#   usvt-launch deploy/pipeline-lockstep.yaml --exit-when track --var dataset=DIR --var seq=NAME --var out=FILE
# sync_readers: how many readers of the synced frames sync waits for before taking input (the cluster stage;
# the tracker gets the ego pose it needs with the clusters). Raise it for an extra reader that must see
# every frame.
launch:
  order: [sync, detect, cluster, track, ingest]
  defaults: [tracker=bytetrack, rcm=on, detector=file, out=tracks.txt, flow_window=8, sync_readers=1]
  common_args: [--dds-config, "{dds_config}", --domain, "{domain}", --log-level, "{log_level}", --lockstep]
  stop_timeout_s: 10
  max_restarts: 0
  health_period_s: 0
  stages:
    sync:
      command: [usvt-sync, --config, "{config_dir}/sync.yaml", --dataset, "{dataset}", --downstream-readers,
                "{sync_readers}"]
    detect:
      command: [usvt-detect, --config, "{config_dir}/detect.yaml", --dataset, "{dataset}", --backend,
                "{detector}"]
    cluster:
      command: [usvt-cluster, --config, "{config_dir}/cluster.yaml"]
    track:
      # The state file ({out}.state, of this run only: {run_id}) keeps track ids unique if the tracker is
      # restarted (max_restarts above); the tracks file is appended frame by frame.
      command: [usvt-track, --config, "{config_dir}/track.yaml", --tracker, "{tracker}", --rcm, "{rcm}",
                --out, "{out}", --state-file, "{out}.state", --run-id, "{run_id}", --exit-after-sequence]
    ingest:
      command: [usvt-ingest, --config, "{config_dir}/ingest.yaml", --dataset, "{dataset}", --seq, "{seq}",
                --eos-readers, "2", --flow-window, "{flow_window}", --quiet]
      restart: never
