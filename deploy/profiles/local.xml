<?xml version="1.0" encoding="UTF-8"?>
<!--
  maglev-hil Fast DDS profiles for running every process on ONE host.
  The only transport is UDPv4 on the loopback interface: discovery and data never leave the
  machine, and no process holds a lock in shared memory another one waits on. The Fast DDS
  shared-memory transport would: a controller SIGKILLed or SIGSTOPped while it held the mutex of
  the plant's port makes the plant's receive thread throw "owner died" (issue "fault
  isolation"). The one exception is plant/sample, delivered by data sharing (qos.xml): only the
  plant writes it, so a reader's lock is met inside the plant's write(), where it is one missed
  sample. Measured cost against shared memory: bench/transport-ab.sh, tests/README.md.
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
