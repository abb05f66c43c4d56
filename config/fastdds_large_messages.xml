<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profile for the forecaster's large outputs (docs/node.md, "Large outputs over
  Fast DDS"). The default shared-memory segment of a participant is 512 KB; the occupancy
  cloud is 2-4 MB (up to max_occupancy_points voxels of 20 bytes), so without a larger
  segment it does not go through shared memory whole. 32 MB holds several forecasts'
  messages in flight. A sample sits in its writer's segment, so the publishing process's
  profile decides: the forecaster and occ-forecast replay load this file themselves
  (ros/fastdds.py) unless FASTRTPS_DEFAULT_PROFILES_FILE, FASTDDS_DEFAULT_PROFILES_FILE or
  FASTDDS_BUILTIN_TRANSPORTS is set. Other publishers of large messages can use it too:
    export FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/fastdds_large_messages.xml
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm_large_messages</transport_id>
      <type>SHM</type>
      <segment_size>33554432</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="occ_forecast_large_messages" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm_large_messages</transport_id>
        <transport_id>udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
