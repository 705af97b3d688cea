<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS profiles of the walking_mpc nodes (walking_mpc.nodes.bound_reader_memory sets
  FASTRTPS_DEFAULT_PROFILES_FILE to this file and RMW_FASTRTPS_USE_QOS_FROM_XML=1 when the
  user set neither). With RMW_FASTRTPS_USE_QOS_FROM_XML the history memory policy and the
  publication mode come from here; every other QoS still comes from the node.

  Readers: DYNAMIC, each sample's payload is allocated for it and freed once taken. rmw's
  default (PREALLOCATED_WITH_REALLOC) keeps the largest payload ever received for reuse: one
  refused 16 MB footsteps message left +15.8 MiB in the generator for good; with DYNAMIC
  +0.7 MiB (python3 -m walking_mpc.tools.faults with cases oversized).
  Writers: what rmw_fastrtps sets by default (PREALLOCATED_WITH_REALLOC, ASYNCHRONOUS).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_reader profile_name="walking_mpc_reader" is_default_profile="true">
    <historyMemoryPolicy>DYNAMIC</historyMemoryPolicy>
  </data_reader>
  <data_writer profile_name="walking_mpc_writer" is_default_profile="true">
    <qos>
      <publishMode>
        <kind>ASYNCHRONOUS</kind>
      </publishMode>
    </qos>
    <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
  </data_writer>
</profiles>
