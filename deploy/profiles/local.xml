<?xml version="1.0" encoding="UTF-8"?>
<!--
  maglev-hil Fast DDS profiles for running every process on ONE host.
  Shared memory is the only transport: discovery and data never leave the machine
  (no multicast on the lab network), and the 10 kHz topics use data sharing.
  Load together with qos.xml.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>maglev_shm</transport_id>
        <type>SHM</type>
        <!-- 10 kHz * ~300 B plus 100-tick trace batches: 2 MiB segments leave ample room -->
        <segment_size>2097152</segment_size>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="maglev_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>maglev_shm</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <!-- The default 20 s lease makes a killed process look alive for far too long. -->
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

  </profiles>
</dds>
