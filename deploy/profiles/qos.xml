<?xml version="1.0" encoding="UTF-8"?>
<!--
  maglev-hil QoS per topic role, shared by every deployment. The code asks for
  "<role>_writer" / "<role>_reader" (transport/topics.h maps topics to roles);
  partitions are set in code (one per rig, "rig/<name>"). Load together with one
  participant file: local.xml (one host) or lab.xml (lab network).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- plant/sample: best effort, newest value only, data sharing on one host, unless
         `plant_server` with peer isolation on (the default with real rig I/O) turns it off for the
         plant's writer: in data sharing the writer takes each reader's notification mutex, so a
         controller stopped or killed holding it blocks the plant's write up to Fast DDS's 1 s
         lock timeout (then it throws, caught in write() and counted). -->
    <data_writer profile_name="loop_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="loop_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- controller/command: the same QoS; the plant's reader decides the path. Its default,
         command_reader, has no data sharing: with it a controller would take a mutex in a
         segment the plant's own listener thread waits on, and a controller killed holding it
         makes that thread throw "owner died" (the crash of issue "fault isolation"); over the
         UDP loopback the plant's receive thread only ever reads a socket. With
         `plant_server` with peer isolation off (the simulator's default) the plant reads with
         loop_reader instead, and the writers below meet it by data sharing. -->
    <data_writer profile_name="command_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="command_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- plant/trace, controller/trace: lossless, asynchronous, bounded. -->
    <data_writer profile_name="trace_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>2000</max_samples></resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec></max_blocking_time>
        </reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <!-- DYNAMIC: each trace payload is allocated on arrival and freed once taken. With the
         default pool Fast DDS kept every payload a backlog ever needed (up to max_samples × ~50
         KB) and never returned it: resident memory of the recorder stepped up whenever a backlog
         set a new record (the soak). The writer keeps its pool: 2000 unacknowledged messages are
         what lets a recorder that died go unnoticed for its lease without a live one losing. -->
    <data_reader profile_name="trace_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos><max_samples>2000</max_samples></resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- controller/status, plant/stats: reliable, ~10 Hz. -->
    <data_writer profile_name="status_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="status_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec></lease_duration>
        </liveliness>
      </qos>
    </data_reader>

    <!-- supervisor/directive, supervisor/state, plant/info, recorder/control, recorder/status: the
         latest value, late joiners get it.
         Every reliable writer here heartbeats every 100 ms (Fast DDS's default is 3 s): a reliable
         reader holds back every newer sample until a lost one is repaired, and the repair waits
         for a heartbeat. With 3 s one packet lost on a busy loopback stalled recorder/status
         (and would stall the supervisor's heartbeat, supervisor/state) for longer than the 1 s
         timeouts that watch them. A writer with nothing unacknowledged sends none. -->
    <data_writer profile_name="latched_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="latched_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- supervisor/event, supervisor/request: every one delivered, late joiners get the history.
         The supervisor keeps its last 100 events for them (every event is in the recording):
         each kept event costs its writer ~1.2 KiB of resident memory, measured, so 1000 kept the
         supervisor growing for the first ~80 min of a busy soak (12 events/min) and sent every
         `supervisor ctl` 1000 old events to filter. -->
    <data_writer profile_name="event_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="event_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
      </topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
    <!-- supervisor/request: every request delivered, but never replayed to a late joiner. -->
    <data_writer profile_name="request_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="request_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
