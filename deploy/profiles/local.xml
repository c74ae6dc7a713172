<?xml version="1.0" encoding="UTF-8"?>
<!--
  maglev-hil Fast DDS profiles for running every process on ONE host.
  The only transport is UDPv4 on the loopback interface: discovery and data never leave the
  machine, and no process holds a lock in the Fast DDS shared-memory transport another one
  waits on: a controller SIGKILLed or SIGSTOPped while it held the mutex of the plant's port
  made the plant's receive thread throw "owner died" (issue "fault isolation"). Data sharing
  (qos.xml) still carries plant/sample and controller/command between processes of one host
  unless the plant runs `--peer-isolation on` (the default with real rig I/O). Measured costs:
  bench/README.md.
  Load together with qos.xml.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>maglev_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <!-- 10 kHz commands and 100-tick trace batches: room for a stalled reader's backlog -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="maglev_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>maglev_loopback</transport_id>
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
