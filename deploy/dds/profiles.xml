<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS 2.9 QoS profiles of urbantoll. "urbantoll serve, option profile = deploy/dds/profiles.xml"
     loads this file and creates its entities from the profiles named below; without it the
     server uses the same values programmatically (services/server/dds_context.cpp).
     Writer profiles for publishers (gateways, `urbantoll replay`) are given for reference. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Default transports of Fast DDS (UDPv4 + SHM on the same host). -->
    <participant profile_name="urbantoll_participant">
      <rtps>
        <name>urbantoll-serve</name>
        <!-- Vehicles notice a dead server within 5 s (default 20 s) and re-send to its successor. -->
        <builtin>
          <discovery_config>
            <leaseDuration><sec>5</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- Epochs (keyed by vehicle). Keep-last 100 lost samples in a 37 ms stall at 20k epochs/s
         (issue 3): deep per-vehicle history; up to 200000 vehicles (instances). Fast DDS requires
         max_samples unlimited or >= max_instances * max_samples_per_instance. -->
    <data_reader profile_name="urbantoll_epoch_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>2000</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>-1</max_samples>
          <max_instances>200000</max_instances>
          <max_samples_per_instance>2000</max_samples_per_instance>
          <allocated_samples>1000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_reader>

    <!-- Ephemerides, keyed by (system, prn, issue of data): transient-local so a server that
         starts late gets the current set; keep-all. No data sharing (see dds_context.cpp). -->
    <data_reader profile_name="urbantoll_ephemeris_reader">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>-1</max_samples>
          <max_instances>20000</max_instances>
          <max_samples_per_instance>16</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <data_reader profile_name="urbantoll_ionosphere_reader">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>-1</max_samples>
          <max_instances>20000</max_instances>
          <max_samples_per_instance>16</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_reader>

    <!-- Fixes (keyed by vehicle): reliable, volatile; up to 1000 unacknowledged fixes per vehicle
         (keep-last 100 lost fixes to a replay reading at full speed; acknowledged fixes are freed). -->
    <data_writer profile_name="urbantoll_fix_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>-1</max_samples>
          <max_instances>200000</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>20000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <!-- serve --zones: charge events (server/dds_context.cpp charge_writer_qos: the store is the
         record, 100 unacknowledged events per vehicle are minutes of a lagging reader). -->
    <data_writer profile_name="urbantoll_charge_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>100</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>-1</max_samples>
          <max_instances>200000</max_instances>
          <max_samples_per_instance>100</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <!-- For publishers: epochs reliable keep-all with a bounded queue (write() blocks instead of
         dropping), ephemerides and ionosphere transient-local. allocated_samples = max_samples:
         Fast DDS 2.9 grows a matched reader's change list one element at a time beyond
         allocated_samples (a copy of the list per write while the reader lags). Few samples in
         flight per vehicle and a 5 ms heartbeat: the reliable protocol's cost grows with the
         samples in flight (urbantoll replay: 500 in all, at least 4 per vehicle). -->
    <data_writer profile_name="urbantoll_epoch_writer">
      <topic>
        <historyQos>
          <kind>KEEP_ALL</kind>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>400000</max_samples>
          <max_instances>100000</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>400000</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time>
            <sec>5</sec>
          </max_blocking_time>
        </reliability>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <data_writer profile_name="urbantoll_ephemeris_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>-1</max_samples>
          <max_instances>20000</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
        </resourceLimitsQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <data_sharing>
          <kind>OFF</kind>
        </data_sharing>
      </qos>
    </data_writer>
  </profiles>
</dds>
