<?xml version="1.0" encoding="UTF-8"?>
<!--
  cavs_tasks: Fast DDS (2.14, ROS 2 Jazzy) profile for every node on one host, the
  default: the fingertip cameras' two 640x480 bgr8 streams at 30 Hz, and everything
  else, over shared memory only.

  Select it before the first node of a process is created:
    FASTRTPS_DEFAULT_PROFILES_FILE=<this file>
  (cavs_tasks.drivers.ros2.profiles.fastdds_environment()). rmw_fastrtps (Jazzy)
  always applies the default participant profile, so only transports are set here;
  QoS stays as set in code.

  Why shared memory only, and not large_data.xml (issue 9):
  - large_data.xml's LARGE_DATA transports open TCP channels between participants
    even on one host, where shared memory carries the data. Fast DDS 2.14.5 (the
    version on PyPI) deletes a participant by locking each TCP channel's read mutex
    before shutting its socket down, while the channel's reader thread holds that
    mutex, blocked in recv() until the peer sends or closes. A participant deleted
    while a connected peer is alive and silent waits forever, inside rclpy's node
    destruction, holding the GIL. Seen with gdb in this suite: the main thread in
    TCPChannelResourceBasic::disconnect() under rmw_destroy_node, reader threads in
    recv() and poll(). Upstream fixed it after 2.14.5 (eProsima/Fast-DDS#6066, shut
    the socket down first).
  - With max_msg_size above one frame, a frame travels unfragmented, and the segment
    Fast DDS sizes for it holds several frames of both cameras, as with LARGE_DATA.
  - Discovery runs over shared memory too, so this profile reaches only this host.
    For a camera or an operator PC on another host, select large_data.xml on every
    host (and mind the teardown hang above until the PyPI wheel has the fix).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="cavs_tasks_participant" is_default_profile="true">
      <rtps>
        <!-- 2 MB messages: a 640x480x3 frame (921,600 bytes plus header) in one piece. -->
        <builtinTransports max_msg_size="2MB" sockets_size="4MB">SHM</builtinTransports>
      </rtps>
    </participant>

  </profiles>
</dds>
