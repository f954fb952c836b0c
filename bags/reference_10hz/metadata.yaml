rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  relative_file_paths:
  - reference_10hz_0.mcap
  duration:
    nanoseconds: 25540731988
  starting_time:
    nanoseconds_since_epoch: 1797474193801183617
  message_count: 4469
  topics_with_message_count:
  - topic_metadata:
      name: /scenario
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline: &id001
          sec: 0
          nsec: 0
        lifespan: *id001
        liveliness: automatic
        liveliness_lease_duration: *id001
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_all
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline: &id002
          sec: 0
          nsec: 0
        lifespan: *id002
        liveliness: automatic
        liveliness_lease_duration: *id002
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1248
  - topic_metadata:
      name: /ltd/couplings
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_all
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline: &id003
          sec: 0
          nsec: 0
        lifespan: *id003
        liveliness: automatic
        liveliness_lease_duration: *id003
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1248
  - topic_metadata:
      name: /ltd/vehicles
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_all
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline: &id004
          sec: 0
          nsec: 0
        lifespan: *id004
        liveliness: automatic
        liveliness_lease_duration: *id004
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1248
  - topic_metadata:
      name: /ltd/summary
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline: &id005
          sec: 0
          nsec: 0
        lifespan: *id005
        liveliness: automatic
        liveliness_lease_duration: *id005
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1
  - topic_metadata:
      name: /mb/wheel_forces
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_all
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline: &id006
          sec: 0
          nsec: 0
        lifespan: *id006
        liveliness: automatic
        liveliness_lease_duration: *id006
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 714
  - topic_metadata:
      name: /mb/summary
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline: &id007
          sec: 0
          nsec: 0
        lifespan: *id007
        liveliness: automatic
        liveliness_lease_duration: *id007
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1
  - topic_metadata:
      name: /twin/indexes
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_all
        depth: 1000
        reliability: reliable
        durability: volatile
        deadline: &id008
          sec: 0
          nsec: 0
        lifespan: *id008
        liveliness: automatic
        liveliness_lease_duration: *id008
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 4
  - topic_metadata:
      name: /twin/summary
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 1
        reliability: reliable
        durability: transient_local
        deadline: &id009
          sec: 0
          nsec: 0
        lifespan: *id009
        liveliness: automatic
        liveliness_lease_duration: *id009
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 1
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 100
        reliability: reliable
        durability: transient_local
        deadline: &id010
          sec: 0
          nsec: 0
        lifespan: *id010
        liveliness: automatic
        liveliness_lease_duration: *id010
        avoid_ros_namespace_conventions: false
      type_description_hash: ''
    message_count: 3
  compression_format: ''
  compression_mode: ''
  files:
  - path: reference_10hz_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797474193801183617
    duration:
      nanoseconds: 25540731988
    message_count: 4469
  custom_data:
    recorder: rail_safety
  ros_distro: jazzy
