<?xml version="1.0" encoding="UTF-8"?>
<!-- The participant profile affordflow uses by default (built in code; this file is the same
     settings for your own Fast DDS programs): shared memory + UDPv4 on 127.0.0.1 only, builtin
     transports off. Processes on this machine discover each other; nothing leaves it.
     Use: FASTRTPS_DEFAULT_PROFILES_FILE=local_only.xml your_program -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>affordflow_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>affordflow_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="affordflow_local_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>affordflow_shm</transport_id>
          <transport_id>affordflow_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>5</sec>
              <nanosec>0</nanosec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
