rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 7650000000
  starting_time:
    nanoseconds_since_epoch: 10000000
  message_count: 7003
  topics_with_message_count:
  - topic_metadata:
      name: /air_data/static_pressure
      type: sensor_msgs/msg/FluidPressure
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /air_data/temperature
      type: sensor_msgs/msg/Temperature
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /air_data/velocity
      type: geometry_msgs/msg/Vector3Stamped
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /air_data/wind
      type: geometry_msgs/msg/Vector3Stamped
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /diagnostics
      type: diagnostic_msgs/msg/DiagnosticArray
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 7
  - topic_metadata:
      name: /odom
      type: nav_msgs/msg/Odometry
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /phase
      type: std_msgs/msg/String
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 1\n  reliability: reliable\n\
        \  durability: transient_local\n  deadline:\n    sec: 2147483647\n    nsec:\
        \ 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness:\
        \ automatic\n  liveliness_lease_duration:\n    sec: 2147483647\n    nsec:\
        \ 4294967295\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 1
  - topic_metadata:
      name: /pose
      type: geometry_msgs/msg/PoseStamped
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /toggles
      type: sensor_msgs/msg/Joy
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: best_effort\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 101
  - topic_metadata:
      name: /toggles/applied
      type: sensor_msgs/msg/Joy
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  - topic_metadata:
      name: /twist
      type: geometry_msgs/msg/TwistStamped
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 10\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: automatic\n\
        \  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n\
        \  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 766
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - sample_toggles.mcap
  files:
  - path: sample_toggles.mcap
    starting_time:
      nanoseconds_since_epoch: 10000000
    duration:
      nanoseconds: 7650000000
    message_count: 7003
  custom_data: {}
  ros_distro: kilted
