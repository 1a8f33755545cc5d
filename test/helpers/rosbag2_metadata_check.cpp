// Decodes a bag's metadata as rosbag2 (Jazzy and later) does before `ros2 bag info` or `ros2 bag play`
// can open it, with the same yaml-cpp conversions: rosbag2_storage's yaml.hpp (BagMetadata,
// TopicMetadata for version >= 9, FileInformation) and qos.cpp (a list of QoS mappings with policy
// names, {sec, nsec} durations as uint64). A conversion rosbag2 would fail fails here too, with
// yaml-cpp's message. Written for the tests; it mirrors the decoder, it does not copy it.
//
// usage: rosbag2_metadata_check FILE            FILE is a bag directory's metadata.yaml
//        rosbag2_metadata_check FILE --bare     FILE holds the "serialized_metadata" of the MCAP
//                                               metadata record "rosbag2" (no outer key)
// Prints one line per topic and a summary line; exits 1 with the reason if decoding fails.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <iostream>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

// rmw_qos_*_policy_from_str: any other name decodes to UNKNOWN, and no publisher can be created with it.
const std::set<std::string> kHistory{"system_default", "keep_last", "keep_all"};
const std::set<std::string> kReliability{"system_default", "reliable", "best_effort", "best_available"};
const std::set<std::string> kDurability{"system_default", "transient_local", "volatile", "best_available"};
const std::set<std::string> kLiveliness{"system_default", "automatic", "manual_by_topic", "best_available"};

std::string policy(const YAML::Node & node, const std::set<std::string> & names, const std::string & what) {
  const auto value = node.as<std::string>();
  if (!names.count(value)) {
    throw std::runtime_error("unknown " + what + " policy '" + value + "'");
  }
  return value;
}

std::string duration(const YAML::Node & node) {  // convert<rmw_time_t>::decode
  return std::to_string(node["sec"].as<uint64_t>()) + "." + std::to_string(node["nsec"].as<uint64_t>());
}

std::string qos(const YAML::Node & node) {  // convert<rclcpp::QoS>::decode, version 9 branch
  int history_int = -1;
  if (YAML::convert<int>::decode(node["history"], history_int)) {
    throw std::runtime_error("history given as a number: that is the version 8 encoding");
  }
  const auto history = policy(node["history"], kHistory, "history");
  std::string out = "history=" + history;
  if (history == "keep_last") {
    out += " depth=" + std::to_string(node["depth"].as<int>());
  }
  out += " reliability=" + policy(node["reliability"], kReliability, "reliability");
  out += " durability=" + policy(node["durability"], kDurability, "durability");
  out += " deadline=" + duration(node["deadline"]);
  out += " lifespan=" + duration(node["lifespan"]);
  out += " liveliness=" + policy(node["liveliness"], kLiveliness, "liveliness");
  out += " lease=" + duration(node["liveliness_lease_duration"]);
  out += std::string(" avoid_ros_namespace_conventions=") +
         (node["avoid_ros_namespace_conventions"].as<bool>() ? "true" : "false");
  return out;
}

void decode(const YAML::Node & metadata) {  // convert<BagMetadata>::decode
  const int version = metadata["version"].as<int>();
  if (version < 9) {
    throw std::runtime_error("version " + std::to_string(version) + " < 9");
  }
  const auto storage = metadata["storage_identifier"].as<std::string>();
  metadata["duration"]["nanoseconds"].as<uint64_t>();
  metadata["starting_time"]["nanoseconds_since_epoch"].as<uint64_t>();
  const auto message_count = metadata["message_count"].as<uint64_t>();
  const auto & topics = metadata["topics_with_message_count"];
  if (!topics.IsSequence()) {
    throw std::runtime_error("topics_with_message_count is not a sequence");
  }
  uint64_t counted = 0;
  for (const auto & topic : topics) {
    const auto & meta = topic["topic_metadata"];
    const auto name = meta["name"].as<std::string>();
    const auto type = meta["type"].as<std::string>();
    const auto format = meta["serialization_format"].as<std::string>();
    const auto & profiles = meta["offered_qos_profiles"];
    if (!profiles.IsSequence()) {  // convert<std::vector<rclcpp::QoS>>::decode returns false
      throw YAML::TypedBadConversion<std::vector<std::string>>(profiles.Mark());
    }
    const auto hash = meta["type_description_hash"].as<std::string>();
    const auto count = topic["message_count"].as<uint64_t>();
    counted += count;
    std::cout << "topic " << name << " " << type << " " << format << " count=" << count << " hash=" << hash;
    for (const auto & profile : profiles) {
      std::cout << " | " << qos(profile);
    }
    std::cout << "\n";
  }
  metadata["relative_file_paths"].as<std::vector<std::string>>();
  metadata["compression_format"].as<std::string>();
  metadata["compression_mode"].as<std::string>();
  for (const auto & file : metadata["files"]) {  // convert<FileInformation>::decode
    file["path"].as<std::string>();
    file["starting_time"]["nanoseconds_since_epoch"].as<uint64_t>();
    file["duration"]["nanoseconds"].as<uint64_t>();
    file["message_count"].as<uint64_t>();
  }
  for (const auto & entry : metadata["custom_data"]) {
    entry.first.as<std::string>();
    entry.second.as<std::string>();
  }
  const auto distro = metadata["ros_distro"].as<std::string>();
  std::cout << "bag version=" << version << " storage=" << storage << " messages=" << message_count
            << " counted=" << counted << " distro=" << distro << "\n";
}

}  // namespace

int main(int argc, char ** argv) {
  if (argc < 2) {
    std::cerr << "usage: rosbag2_metadata_check FILE [--bare]\n";
    return 2;
  }
  try {
    const YAML::Node root = YAML::LoadFile(argv[1]);
    const bool bare = argc > 2 && std::string(argv[2]) == "--bare";
    decode(bare ? root : root["rosbag2_bagfile_information"]);
  } catch (const std::exception & error) {
    std::cerr << "rosbag2 would refuse this bag: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
