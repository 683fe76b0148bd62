<?xml version="1.0" encoding="UTF-8"?>
<!--
  benchmarks.bench_dds_frames, configuration shm_segment: the option the issue
  names first, a shared-memory transport with a larger segment, next to UDP for
  discovery. The default segment (512 KiB) is smaller than one 921,600-byte frame;
  16 MiB holds about 18. Samples are still cut into 65,500-byte fragments, the
  UDP limit, because Fast DDS fragments to the smallest transport's limit.
  Selected with FASTRTPS_DEFAULT_PROFILES_FILE.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>cavs_shm</transport_id>
        <type>SHM</type>
        <!-- 16 MiB: about 18 frames of 640x480x3 bytes. -->
        <segment_size>16777216</segment_size>
        <!-- Buffer descriptors the receiving port queues (Fast DDS default 512). -->
        <port_queue_capacity>1024</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <!-- UDP stays for discovery, which always runs over UDP when it is present. -->
        <transport_id>cavs_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="cavs_tasks_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>cavs_shm</transport_id>
          <transport_id>cavs_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

  </profiles>
</dds>
