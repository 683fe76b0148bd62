# ROS 2 names, QoS and joint names of the cavs_tasks ROS 2 backend and of `cavs-tasks sim-node`.
#
# A user file (`--ros-config FILE`, `sim-node --config FILE`) overrides any of these keys and
# only those; an unknown key is an error. Defaults follow ur_robot_driver (UR5) and
# ros2_control; DESIGN.md has the topic table. Numbers the paper does not give say where they
# come from. Units: m, rad, s, Hz.
schema_version: 1

node_name: cavs_tasks          # the backend's node (sim-node's is cavs_sim)
base_frame: base               # ur_robot_driver's "base": the controller's base frame, in which
                               # the UR DH table (and so the IK) is written
fastdds_profile: local_shm     # a Fast DDS XML profile shipped in drivers/ros2/profiles, applied
                               # before the process's first participant unless the environment
                               # already names one; null: leave the middleware as configured.
                               # local_shm: one host, shared memory only; large_data: adds TCP
                               # for other hosts (its XML says when its teardown can hang)
startup_timeout_s: 10.0        # wait this long for the first frame of each camera and the first
                               # joint states (not in the paper: a few seconds of DDS discovery)

clock:
  use_sim_time: false          # true: the clock is /clock (sim-node with --time-scale != 1)
  topic: /clock
  max_pause_s: 0.15            # sim time only: time stands still this long (wall s) when /clock
                               # stops, as the simulation does; then the source is taken as dead
                               # and time goes on at the wall rate, so streams go stale and stop
                               # the run. Not from ROS (ROS time waits forever): sim-node's
                               # stalls measured up to 0.16 s on a loaded 2-core machine
                               # (benchmarks/bench_frame_gaps.py); 0.15 + the loop's 0.2 s
                               # stale limit sees a dead sim-node within 0.5 s

topics:
  joint_states: /joint_states                                          # sensor_msgs/JointState
  joint_trajectory: /scaled_joint_trajectory_controller/joint_trajectory  # trajectory_msgs/JointTrajectory
  cartesian_target: /cartesian_motion_controller/target_frame          # geometry_msgs/PoseStamped
  tcp_pose: /tcp_pose_broadcaster/pose                                 # geometry_msgs/PoseStamped
  finger_commands: /gripper/finger_position_controller/commands        # std_msgs/Float64MultiArray
  finger_states: /gripper/joint_states                                 # sensor_msgs/JointState
  image: /fingertip/{finger}/image_raw                                 # sensor_msgs/Image
  compressed_image: /fingertip/{finger}/image_raw/compressed           # sensor_msgs/CompressedImage (camera-node)
  camera_info: /fingertip/{finger}/camera_info                         # sensor_msgs/CameraInfo (camera-node)
  red_area: /fingertip/{finger}/red_area                               # geometry_msgs/Vector3Stamped (camera-node)
  r_img: /fingertip/{finger}/r_img                                     # std_msgs/Float64
  friction_mode: /fingertip/{finger}/friction_mode                     # std_msgs/String
  diagnostics: /diagnostics                                            # diagnostic_msgs/DiagnosticArray
  tree: /cavs_tasks/tree                                               # std_msgs/String
  wrench: /force_torque_sensor_broadcaster/wrench                      # geometry_msgs/WrenchStamped
  operator_target: /cavs_tasks/operator/target    # trajectory_msgs/MultiDOFJointTrajectory: an operator
                                                 # step's motion (the TCP's timed poses, base frame),
                                                 # announced when it asks, empty when it ends
  operator_done: /cavs_sim/person/done           # std_msgs/Header: sim-node's simulated person
                                                 # (--operator-hands) let go of the arm after the
                                                 # motion announced at header.stamp

services:                      # std_srvs/Trigger
  start: /cavs_tasks/start
  stop: /cavs_tasks/stop
  continue: /cavs_tasks/continue
  sim_verdict: /cavs_sim/verdict          # offered by sim-node only; message: JSON verdict
  sim_calibration: /cavs_sim/calibration  # offered by sim-node only; message: JSON SC references
  timeout_s: 2.0               # longest wait for a service answer (not in the paper)
  wait_for_start: false        # true: a run begins only once /cavs_tasks/start is called

qos:                           # keep-last profiles of drivers/ros2/qos.py
  images: reliable             # with the shipped local_shm profile, reliable keep-last-1 loses
                               # no frame (benchmarks/bench_dds_frames.py, README)
  states: reliable             # joint states and TCP pose (the UR driver publishes reliable)
  commands: reliable           # ros2_control's command subscribers are reliable
  depth: 1                     # keep only the newest sample: the loop acts on the newest frame

cameras:
  rate_hz: 30.0                # nominal fingertip camera rate (the simulator's; not in the paper)
  decode: cdr                  # cdr: read the serialized bytes (image_from_cdr; bgr8 is not
                               # copied); message: build sensor_msgs/Image objects
  measure: frames              # frames: subscribe to topics.image and measure each frame's red
                               # area in the friction loop; camera: subscribe to topics.red_area
                               # (measured at the camera: camera-node, sim-node --camera-side),
                               # no image is read. Either way r_img is the area over the loop's
                               # own SC reference (calibration.source), and the same QoS, stale
                               # and late limits apply
  wake_on_frames: true         # a run's wait ends when a new frame (or finger state) arrives, so
                               # the friction loop steps on a frame as soon as the finger position
                               # at its capture is known, instead of at its next look

arm:
  command: joint_trajectory    # joint_trajectory (UR IK, nearest solution) or cartesian
  joint_names: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint,
                wrist_1_joint, wrist_2_joint, wrist_3_joint]
  tool_z_m: 0.15               # flange to TCP (the fingertips) along the flange z axis; not in
                               # the paper: a parallel gripper's length (Robotiq 2F-85: 0.15 m)
  max_speed_m_s: 0.25          # the simulator's ArmLimits; moderate UR5 values
  max_angular_speed_rad_s: 1.5
  waypoint_spacing_m: 0.01     # a straight Cartesian segment is sent as joint points this far
  waypoint_spacing_rad: 0.1    # apart, so joint interpolation stays on the line (< 0.1 mm off)
  max_joint_step_rad: 0.5      # a larger jump between neighbouring points is an IK branch flip:
                               # the motion is refused
  joint_tolerance_rad: 0.002   # goal tolerance per joint (about 1.6 mm at the UR5's 0.8 m reach)
  position_tolerance_m: 0.001  # goal tolerance of the TCP (cartesian)
  orientation_tolerance_rad: 0.01
  timeout_factor: 1.5          # a motion fails unless it arrives by factor * planned duration
  timeout_margin_s: 2.0        #   + margin (acceleration, scaling by the UR speed slider)
  state_timeout_s: 0.5         # a running motion fails when its state topic is silent this long
  hold_time_s: 0.1             # time_from_start of the single hold point sent by stop/cancel
  cartesian_rate_hz: 50.0      # cartesian targets are streamed along the path at this rate

wrench:                        # the wrist force/torque sensor (ur_robot_driver's
  enabled: true                # force_torque_sensor_broadcaster); false: a robot without one
                               # (leaves that pull or tug then fail at setup, naming it)
  rate_hz: 50.0                # nominal rate: sim-node publishes it with its states (50 Hz);
                               # an e-series UR publishes 500 Hz
  stale_after_s: 0.2           # no reading arrived for this long (run clock): the sensor is
                               # stale and a read is refused. The fingertip cameras' limit
                               # (drivers.base.STALE_AFTER_S), ten periods at 50 Hz; 0.1 s was
                               # too tight: a reading 0.11 s old stopped a run over DDS under load
  max_age_s: 1.0               # the newest reading older than this: refused (a backed-up
                               # stream), as the friction loop's max_age_s

gripper:
  joint_names: {left: gripper_left_finger_joint, right: gripper_right_finger_joint}
  min_m: -0.004                # finger travel (drivers/base: undeformed CAVS surface from the
  max_m: 0.020                 # centre plane, opening positive); the simulator's GripperSettings
                               # (sim-node's gripper takes these values)

reporting:
  status_rate_hz: 30.0         # r_img and friction mode are published at up to this rate
  diagnostics_period_s: 1.0    # /diagnostics period (ROS convention: about 1 Hz)
  delivery_window_s: 2.0       # the delivery rate is counted over this window

calibration:
  source: auto                 # auto: sim-node's service if offered, else none (the tree
                               # calibrates); sim (required); files; config; none
  files: null                  # {left: PATH, right: PATH}: perception calibration records
                               # (cavs_tasks/perception/calibration.py), for source: files;
                               # relative to this file's folder
  reference_px: null           # {left: px, right: px}: SC reference red areas, for source: config

camera_node:                   # `cavs-tasks camera-node`, the fingertip camera driver
  node_name: fingertip_camera
  start: /fingertip_camera/start          # std_srvs/Trigger: open the cameras and publish
  stop: /fingertip_camera/stop            # std_srvs/Trigger: release the cameras
  calibrate: /fingertip_camera/calibrate  # std_srvs/Trigger: SC reference of each camera
  calibration_frames: 30       # frames a calibration takes the median of (1 s at 30 Hz; not in
                               # the paper: enough to reject an odd frame)
  reconnect_period_s: 1.0      # a camera that cannot be opened, or stopped delivering, is
                               # reopened this often (not in the paper)
  jpeg_quality: 80             # CompressedImage quality, as run.mcap's (about 1.5 % on the red
                               # area of a decoded frame, README "Recording's cost")

sim_node:
  node_name: cavs_sim
  state_rate_hz: 50.0          # joint states, TCP pose and finger states, in sim time
  reference_joints_rad: [3.141593, -1.570796, 1.570796, -1.570796, -1.570796, 0.0]
                               # the IK branch the simulated arm starts on: elbow up, tool down,
                               # facing +x of the base frame
