<?xml version="1.0" encoding="UTF-8"?>
<!--
  cavs_tasks: Fast DDS (2.14, ROS 2 Jazzy) profile for the fingertip cameras, two
  640x480 bgr8 streams at 30 Hz between processes on one host.

  Select it before the first node of a process is created:
    FASTRTPS_DEFAULT_PROFILES_FILE=<this file>
  (cavs_tasks.drivers.ros2.profiles.fastdds_environment()). rmw_fastrtps (Jazzy)
  always applies the default participant profile, so only transports are set here.
  Endpoint settings stay rmw's: QoS from code, synchronous publication and the
  PREALLOCATED_WITH_REALLOC history memory policy. A DYNAMIC_REUSABLE policy would
  need RMW_FASTRTPS_USE_QOS_FROM_XML=1, which also drops rmw's reallocating history
  for discovery data; it measured no better, so it is not used.

  What it changes, and why (measured by benchmarks/bench_dds_frames.py):
  - Fast DDS's defaults cut every sample into fragments of at most 65,500 bytes, the
    UDP limit, even when shared memory carries them, and the default shared-memory
    segment (512 KiB) is smaller than one 921,600-byte frame: best-effort frames lose
    fragments and are dropped whole; reliable frames wait for resent fragments.
  - LARGE_DATA keeps UDP for participant discovery only and moves user data to
    shared memory (TCP for other hosts). With max_msg_size above one frame a frame
    travels unfragmented, and the shared-memory segment Fast DDS sizes for it (about
    8 MB here) holds several frames of both cameras.
  - Data-sharing is not used: Fast DDS offers it only for bounded types, and
    sensor_msgs/Image is unbounded.
  - LARGE_DATA opens a TCP listening port (all interfaces, random port) next to the
    shared memory; ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST still keeps discovery on
    this host.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="cavs_tasks_participant" is_default_profile="true">
      <rtps>
        <!-- 2 MB messages: a 640x480x3 frame (921,600 bytes plus header) in one piece. -->
        <builtinTransports max_msg_size="2MB" sockets_size="4MB">LARGE_DATA</builtinTransports>
      </rtps>
    </participant>

  </profiles>
</dds>
