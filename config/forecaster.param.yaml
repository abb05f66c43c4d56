# Parameters of the `forecaster` node, generated from occ_forecast_ros/ros/params.py
# by `python -m occ_forecast_ros.ros.params --write` (docs/parameters.md is the same table). Load with
#   forecaster --ros-args --params-file config/forecaster.param.yaml
# (the node loads the installed copy of this file by itself when none is given).
/**:
  ros__parameters:
    # ---- model
    # model checkpoint (.pt); empty = the shipped models/cpu-1s.pt (package share directory,
    #   else the source tree)
    checkpoint: ""
    # torch device for the network and the renderer (one of auto, cpu, cuda)
    device: auto
    # CPU threads of the network (torch) and the renderer (numba); 0 = their defaults (one per
    #   core). 2 measured best on a 2-core CPU (BENCHMARKS.md "Node"); 1 leaves a core to
    #   other processes on a shared CPU (range [0, 256])
    num_threads: 2
    # the network's inference engine on the CPU: torch, openvino, onnxruntime; auto = the
    #   fastest candidate measured at start-up (a few timed passes each; /diagnostics
    #   "forecaster: latency" engine, engine_reason); on a GPU torch (one of auto, torch,
    #   openvino, onnxruntime)
    backend: auto
    # network arithmetic (density handed on in float32): fp32; bf16 (a candidate of auto only
    #   where the CPU/GPU computes it natively: AVX512-BF16/AMX, recent GPUs); int8 (openvino,
    #   NNCF-calibrated on calibration_bag, within 1 % of fp32's L1: BENCHMARKS.md "Inference
    #   engines"; a candidate of auto with a calibration_bag, the int8 network beside the
    #   checkpoint (occ-forecast quantize; the shipped checkpoints have one) or one saved by
    #   live_int8); auto = the fastest of those measured (one of auto, fp32, bf16, int8)
    precision: auto
    # precision int8: a bag (or folder of bags) of the sensor's drives whose first samples
    #   calibrate the int8 network (NNCF; 8 samples, seconds at start-up); empty = none (int8
    #   then needs a saved network; auto: see live_int8)
    calibration_bag: ""
    # precision auto without a calibration_bag or a saved int8 network, on a CPU OpenVINO runs
    #   int8 on: calibrate int8 on the first 8 sweeps' own input grids in the background
    #   (about 5 s on 2 cores, forecasting goes on), time it against the running engine in the
    #   node and keep the faster (/diagnostics engine, engine_reason)
    live_int8: true
    # live_int8 saves the int8 network it calibrated here, one entry per network and
    #   OpenVINO/NNCF version, and the next start times it with the other engines instead of
    #   calibrating again; empty = $ROS_HOME/occ_forecast_ros/int8 (~/.ros/...), none = keep
    #   nothing
    int8_cache_dir: ""
    # ---- life cycle
    # configure and activate at start-up (a lifecycle manager is not needed); false = stay
    #   unconfigured until a manager calls change_state
    autostart: true
    # ---- frames, pose and the LiDAR mount
    # frame of every output (the odometry frame the poses are in)
    forecast_frame: odom
    # the odometry child frame (the vehicle): poses are forecast_frame -> base_frame, the
    #   LiDAR mount base_frame -> the cloud's frame_id
    base_frame: base_link
    # where the pose comes from: topic = ~/input/odometry (nav_msgs/Odometry); tf = /tf
    #   forecast_frame -> base_frame, interpolated at the cloud stamp (one of topic, tf)
    odometry_source: topic
    # where the LiDAR mount comes from: tf = the chain base_frame -> cloud frame_id from
    #   /tf_static (and /tf), looked up per cloud; parameters = lidar_xyz and lidar_rotation
    #   (an explicit override) (one of tf, parameters)
    extrinsic_source: tf
    # how long a cloud waits for a transform it needs before it is skipped (counted as
    #   transform_missing) (range [0, 10])
    tf_timeout_s: 0.2
    # frame_id the input clouds must carry; empty = accept any frame_id (with extrinsic_source
    #   tf each frame's own chain is looked up)
    lidar_frame: ""
    # extrinsic_source parameters: T_base_lidar translation x, y, z (m); the parameter file's
    #   value is the simulated car of bags/*.mcap
    lidar_xyz: [1.0, 0.0, 1.85]
    # the LiDAR's height above the road (m), which the CPU presets' level_base grid counts z
    #   from; 0 = the mount rule: base_link's plane where the mount puts it within 0.2 m of
    #   the road estimated from the sweeps, else that estimate (/diagnostics "forecaster:
    #   input" sensor_height) (range [0, 10])
    sensor_height: 0.0
    # extrinsic_source parameters: T_base_lidar rotation: 3 values = roll, pitch, yaw (rad,
    #   fixed axes as in URDF), 4 values = quaternion x, y, z, w
    lidar_rotation: [0.0, 0.0, 0.0]
    # ---- input
    # QoS of ~/input/pointcloud: sensor_data (best effort, depth 5) or reliable (depth 5) (one
    #   of sensor_data, reliable)
    input_qos: sensor_data
    # how far past the newest odometry a cloud stamp may be extrapolated (range [0, 5])
    odom_max_extrapolation_s: 0.1
    # how long a cloud newer than the newest odometry (or before the first) waits for it
    #   before it is skipped (range [0, 5])
    odom_wait_s: 0.2
    # odometry kept for interpolation (s) (range [0.1, 3600])
    odom_max_age_s: 30.0
    # hard cap on the history buffer length (range [1, 1000])
    max_history_frames: 32
    # ---- forecasting
    # cadence: at most one forecast per this much input time; 0 = every cloud (range [0, 60])
    forecast_period_s: 0.0
    # future sensor poses: constant_velocity (from the last two poses) or stationary (one of
    #   constant_velocity, stationary)
    motion_model: constant_velocity
    # ray pattern of ~/output/future_points: empty = the pattern of the first scan in the
    #   cloud's frame (again when the frame or the history changes), or a LiDAR model name
    #   (hdl32e, hdl64e, vlp16, vlp32c, os1-64, ...)
    sensor: ""
    # cap on rendered rays per future step (the pattern is thinned evenly); 0 = every ray of
    #   the sensor model (range [0, 1e+07])
    max_rays: 20000
    # a rendered ray's depth: median = where its transmittance reaches 1/2 (least expected L1
    #   error, no points in open space from a split distribution); expected = the expectation,
    #   the paper's (one of median, expected)
    depth_estimate: median
    # forecast density where the newest sweep saw empty space: carve = zeroed at every future
    #   time, before every output reads it; keep = the network's as it is (one of carve, keep)
    free_space: carve
    # rendered future scans (~/output/future_points): the range of the past returns where the
    #   4 nearest in angle to a ray lie on one surface, the rendered depth elsewhere
    #   (evaluate's 'model + past returns'); the grids are the network's either way
    past_returns: false
    # online self-check: rays of each arriving sweep through the forecast made for its time,
    #   beside the paper's ray tracing on the same rays (/diagnostics "forecaster: self-
    #   check"); 0 = off (range [0, 1e+06])
    self_check_rays: 1024
    # ---- outputs
    # ~/output/occupancy keeps voxels with probability above this (range [0, 1])
    occupancy_threshold: 0.5
    # ~/output/bev/t_<k> cell = max probability of the column's voxels whose centre is this
    #   high above the base frame (m; min, max; a level lidar at its mount's height above it);
    #   [-100.0, 100.0] = the whole grid column
    bev_height_range: [0.3, 3.0]
    # ~/output/occupancy keeps only voxels whose centre is this high above the base frame (m;
    #   min, max; as bev_height_range): the obstacle band a planner needs, without the ground
    #   layer that otherwise fills the cloud; [-100.0, 100.0] = every layer
    occupancy_height_range: [0.3, 3.0]
    # ~/output/bev/horizon cell = max over future steps k (1 = the first) of the BEV
    #   probability times horizon_discount ** (k - 1); 1 = every step in full (range [0, 1])
    horizon_discount: 1.0
    # cap on ~/output/occupancy points (the most probable are kept) (range [1, 5e+07])
    max_occupancy_points: 200000
    # publish ~/output/occupancy
    publish_occupancy: true
    # publish ~/output/bev/t_<k>
    publish_bev: true
    # publish ~/output/bev/horizon
    publish_horizon: true
    # publish ~/output/future_points
    publish_future_points: true
    # ---- diagnostics
    # period of /diagnostics (range [0.05, 60])
    diagnostics_period_s: 1.0
    # diagnostics WARN when p95 pipeline latency is above (range [0, 1e+06])
    latency_warn_ms: 300.0
    # diagnostics ERROR when p95 pipeline latency is above (range [0, 1e+06])
    latency_error_ms: 1000.0
    # diagnostics WARN when the share of clouds skipped by inference over the last window is
    #   above (range [0, 1])
    drop_warn_ratio: 0.5
    # diagnostics ERROR when that share is above (range [0, 1])
    drop_error_ratio: 0.95
    # diagnostics ERROR when no cloud arrived for this long (after the first) (range [0,
    #   3600])
    stale_input_s: 2.0
