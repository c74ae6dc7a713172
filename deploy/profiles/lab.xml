<?xml version="1.0" encoding="UTF-8"?>
<!--
  maglev-hil participant profile for a lab network: UDPv4 only, between hosts and
  between processes on the same host alike (no Fast DDS shared-memory transport: a
  peer killed while it holds a lock there can take a thread of the plant with it,
  see local.xml). plant/sample still goes by data sharing between processes on one
  host (qos.xml). Restrict the interfaces to the lab network with
  <interfaceWhiteList> below (keep 127.0.0.1 in it for processes on one host), and
  keep the 10 kHz loop (plant and its controllers) on one switch. Load together
  with qos.xml.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>maglev_udp</transport_id>
        <type>UDPv4</type>
        <!-- <interfaceWhiteList><address>10.0.0.0</address></interfaceWhiteList> -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="maglev_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>maglev_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
