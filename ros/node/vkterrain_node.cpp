// SPDX-License-Identifier: Apache-2.0
// vkterrain_node: the ROS 1 node (ros/README.md). A thin wrapper over ros/core/node_core.h:
// parameters in, PointCloud2 in, OccupancyGrid and the labelled cloud out.
//   rosrun vkterrain vkterrain_node cloud:=/velodyne_points _backend:=cpu
// Subscribes `cloud`; publishes `~grid` (nav_msgs/OccupancyGrid) and `~points` (the labelled
// cloud) per cloud, in the cloud's frame with the cloud's stamp. With `_temporal:=true` the pose
// of each cloud comes from tf2 (odom_frame -> the cloud's frame at the cloud's stamp).
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "host/common/long_run.h"
#include "ros/core/node_core.h"
#include "ros/ros1/cloud2_msg.h"
#include "ros/ros1/transform_msg.h"

namespace {

using vkt::ros::NodeCore;

// A private parameter as the text set_node_setting takes (rosrun's `_name:=value` arrives
// typed: int, double, bool or string).
bool param_text(const ::ros::NodeHandle& pnh, const std::string& name, std::string& text) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(name, v)) return false;
  char buf[64];
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeString: text = std::string(v); break;
    case XmlRpc::XmlRpcValue::TypeInt: text = std::to_string(int(v)); break;
    case XmlRpc::XmlRpcValue::TypeBoolean: text = bool(v) ? "true" : "false"; break;
    case XmlRpc::XmlRpcValue::TypeDouble:
      std::snprintf(buf, sizeof buf, "%.9g", double(v));
      text = buf;
      break;
    default: text = "<not a scalar>"; break;
  }
  return true;
}

// A private parameter the node does not know (a typo such as _backnd:=cpu) is an error, not a
// silent default.
void check_parameter_names(const ::ros::NodeHandle& pnh) {
  std::vector<std::string> known = vkt::ros::parameter_names(), all;
  known.insert(known.end(), {"queue_size", "latency_csv"});
  if (!pnh.getParamNames(all)) return;
  const std::string prefix = pnh.getNamespace() + "/";
  for (const std::string& full : all) {
    if (full.rfind(prefix, 0) != 0) continue;
    const std::string name = full.substr(prefix.size());
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw std::invalid_argument("~" + name + ": no such parameter");
  }
}

class Node {
 public:
  Node(::ros::NodeHandle& nh, ::ros::NodeHandle& pnh, const vkt::ros::Parameters& parameters,
       int queue_size, const std::string& latency_csv)
      : core_(parameters) {
    if (core_.temporal()) {  // its own thread fills the buffer while a callback waits
      tf_ = std::make_unique<tf2_ros::Buffer>();
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_);
    }
    grid_pub_ = pnh.advertise<nav_msgs::OccupancyGrid>("grid", 10);
    if (core_.point_labels()) points_pub_ = pnh.advertise<sensor_msgs::PointCloud2>("points", 10);
    if (core_.layers()) {
      ground_pub_ = pnh.advertise<sensor_msgs::Image>("ground_height", 10);
      max_pub_ = pnh.advertise<sensor_msgs::Image>("max_height", 10);
      count_pub_ = pnh.advertise<sensor_msgs::Image>("point_count", 10);
      posterior_pub_ = pnh.advertise<sensor_msgs::Image>("posterior", 10);
    }
    vkt::ros::set_fields(points_msg_, vkt::ros::labelled_fields(), vkt::ros::kLabelledFieldCount);
    if (!latency_csv.empty()) {
      latency_ = std::fopen(latency_csv.c_str(), "w");
      if (!latency_) throw std::runtime_error(latency_csv + ": cannot be written");
      std::fprintf(latency_,
                   "seq,stamp,points,fused,tf_ms,convert_ms,fuse_ms,classify_ms,output_ms,"
                   "publish_ms,callback_ms,arrival_ms,frame_ms,features_ms,energy_ms,sweeps_ms,"
                   "point_labels_ms\n");
    }
    sub_ = nh.subscribe("cloud", uint32_t(queue_size), &Node::on_cloud, this,
                        ::ros::TransportHints().tcpNoDelay());
    ROS_INFO("vkterrain_node: listening on %s (queue %d), publishing %s%s%s",
             sub_.getTopic().c_str(), queue_size, grid_pub_.getTopic().c_str(),
             core_.point_labels() ? (" and " + points_pub_.getTopic()).c_str() : "",
             core_.temporal()
                 ? ("; temporal, poses " + core_.odom_frame() + " -> the cloud's frame").c_str()
                 : "");
  }
  ~Node() {
    if (latency_) std::fclose(latency_);
  }

 private:
  // Latency, per cloud: arrival_ms from the message's receipt by roscpp (MessageEvent's receipt
  // time: before it waited in the subscriber's queue) and callback_ms from this callback's
  // start, both to the grid's publication.
  void on_cloud(const ::ros::MessageEvent<sensor_msgs::PointCloud2 const>& event) {
    const auto called = std::chrono::steady_clock::now();
    const sensor_msgs::PointCloud2::ConstPtr& msg = event.getConstMessage();
    const vkt::ros::RigidTransform* pose = core_.temporal() ? cloud_pose(msg->header) : nullptr;
    const double tf_ms = ms_since(called);
    vkt::ros::CloudError error;
    const vkt::ros::NodeOutput* out = nullptr;
    try {
      out = core_.process_grid(vkt::ros::view_of(*msg, fields_), &error, pose);
    } catch (const std::exception& e) {  // a Vulkan failure included: logged, the cloud skipped
      ROS_ERROR("vkterrain_node: cloud %u skipped: %s", msg->header.seq, e.what());
      return;
    }
    if (!out) {
      if (core_.first_of_kind(error))
        ROS_WARN(
            "vkterrain_node: skipped a malformed cloud (seq %u, %s): %s; later clouds with "
            "this fault are skipped without a message",
            msg->header.seq, vkt::ros::fault_name(error.fault), error.text.c_str());
      return;
    }
    if (first_) {
      ROS_INFO("vkterrain_node: first cloud classified on %s (%s, %d CPU threads), sensor %s",
               core_.device().c_str(), core_.backend().c_str(), core_.cpu_threads(),
               core_.sensor().c_str());
      first_ = false;
    }
    const auto publishing = std::chrono::steady_clock::now();
    publish_grid(*msg, *out);
    const double publish_ms = ms_since(publishing), callback_ms = ms_since(called);
    const double grid_output_ms = out->output_ms;  // the occupancy: what the grid waited for
    const double arrival_ms = (::ros::Time::now() - event.getReceiptTime()).toSec() * 1000.0;
    // The labelled cloud and the layers after the grid: the grid's latency does not wait for
    // them (perf/results/ros.md).
    try {
      core_.finish_outputs();
    } catch (const std::exception& e) {
      ROS_ERROR("vkterrain_node: cloud %u: its labelled cloud or layers: %s", msg->header.seq,
                e.what());
      return;
    }
    if (out->point_count) publish_points(*msg, *out);
    if (out->ground_height) {
      publish_layer(ground_pub_, *msg, out->cells, "32FC1", out->ground_height);
      publish_layer(max_pub_, *msg, out->cells, "32FC1", out->max_height);
      publish_layer(count_pub_, *msg, out->cells, "32SC1", out->cell_points);
      if (out->posterior) publish_layer(posterior_pub_, *msg, out->cells, "32FC3", out->posterior);
    }
    if (latency_) {
      const auto& k = out->classify_parts;
      std::fprintf(latency_,
                   "%u,%.9f,%zu,%zu,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,"
                   "%.3f\n",
                   msg->header.seq, msg->header.stamp.toSec(), out->point_count, out->fused_points,
                   tf_ms, out->convert_ms, out->fuse_ms, out->classify_ms, grid_output_ms,
                   publish_ms, callback_ms, arrival_ms, k.frame_ms, k.features_ms, k.energy_ms,
                   k.sweeps_ms, k.point_labels_ms);
      std::fflush(latency_);
    }
  }

  void publish_grid(const sensor_msgs::PointCloud2& cloud, const vkt::ros::NodeOutput& out) {
    grid_msg_.header.stamp = cloud.header.stamp;
    grid_msg_.header.frame_id = cloud.header.frame_id;
    grid_msg_.header.seq = cloud.header.seq;
    auto& info = grid_msg_.info;
    info.map_load_time = cloud.header.stamp;
    info.resolution = out.cell_m;
    info.width = info.height = uint32_t(out.cells);
    info.origin.position.x = out.origin_m[0];
    info.origin.position.y = out.origin_m[1];
    info.origin.position.z = 0;
    info.origin.orientation.w = 1;
    grid_msg_.data.assign(out.occupancy, out.occupancy + size_t(out.cells) * size_t(out.cells));
    grid_pub_.publish(grid_msg_);
  }

  void publish_points(const sensor_msgs::PointCloud2& cloud, const vkt::ros::NodeOutput& out) {
    points_msg_.header = cloud.header;
    points_msg_.height = 1;
    points_msg_.width = uint32_t(out.point_count);
    points_msg_.point_step = vkt::ros::kLabelledPointStep;
    points_msg_.row_step = points_msg_.point_step * points_msg_.width;
    points_msg_.is_bigendian = false;
    points_msg_.is_dense = true;
    points_msg_.data.assign(out.points,
                            out.points + out.point_count * vkt::ros::kLabelledPointStep);
    points_pub_.publish(points_msg_);
  }

  // A cell layer as an image: cells x cells, 4-byte values (three a cell for 32FC3: the
  // posterior), labels.npy's orientation (row 0 ahead, col 0 left), the cloud's header.
  void publish_layer(::ros::Publisher& pub, const sensor_msgs::PointCloud2& cloud, int cells,
                     const char* encoding, const void* values) {
    const uint32_t channels = std::string(encoding) == "32FC3" ? 3 : 1;
    layer_msg_.header = cloud.header;
    layer_msg_.height = layer_msg_.width = uint32_t(cells);
    layer_msg_.encoding = encoding;
    layer_msg_.is_bigendian = 0;
    layer_msg_.step = uint32_t(cells) * 4 * channels;
    const auto* bytes = static_cast<const uint8_t*>(values);
    layer_msg_.data.assign(bytes, bytes + size_t(cells) * layer_msg_.step);
    pub.publish(layer_msg_);
  }

  // The cloud's pose for the temporal fusion: odom_frame -> the cloud's frame at its stamp,
  // waited for up to tf_wait (the player or the driver may send /tf just after the cloud).
  // nullptr when tf2 has none by then: the cloud is classified alone (logged once, with tf2's
  // reason, and again every 100th time with the count).
  const vkt::ros::RigidTransform* cloud_pose(const std_msgs::Header& h) {
    std::string why;
    try {
      if (tf_->canTransform(core_.odom_frame(), h.frame_id, h.stamp,
                            ::ros::Duration(core_.tf_wait_s()), &why)) {
        rigid_transform_of(tf_->lookupTransform(core_.odom_frame(), h.frame_id, h.stamp).transform,
                           pose_);
        return &pose_;
      }
    } catch (const tf2::TransformException& e) {
      why = e.what();
    }
    if (no_pose_++ % 100 == 0)
      ROS_WARN(
          "vkterrain_node: no pose %s -> %s at %.6f within %.3f s (%s): cloud %u classified "
          "alone, not fused (%zu so far)",
          core_.odom_frame().c_str(), h.frame_id.c_str(), h.stamp.toSec(), core_.tf_wait_s(),
          why.empty() ? "no reason given" : why.c_str(), h.seq, no_pose_);
    return nullptr;
  }

  static double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  }

  NodeCore core_;
  std::unique_ptr<tf2_ros::Buffer> tf_;  // with temporal
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  vkt::ros::RigidTransform pose_;
  size_t no_pose_ = 0;  // clouds classified alone for want of a pose
  ::ros::Publisher ground_pub_, max_pub_, count_pub_, posterior_pub_;
  sensor_msgs::Image layer_msg_;  // reused
  ::ros::Subscriber sub_;
  ::ros::Publisher grid_pub_, points_pub_;
  nav_msgs::OccupancyGrid grid_msg_;     // reused: its data keeps its capacity
  sensor_msgs::PointCloud2 points_msg_;  // the same
  std::vector<vkt::ros::Cloud2Field> fields_;
  std::FILE* latency_ = nullptr;
  bool first_ = true;
};

}  // namespace

int main(int argc, char** argv) {
  vkt::tune_heap_for_long_run();  // the node runs for hours: no heap creep (host/common)
  ::ros::init(argc, argv, "vkterrain_node");
  ::ros::NodeHandle nh, pnh("~");
  vkt::ros::Parameters parameters;
  int queue_size = 10;
  std::string latency_csv;
  try {
    check_parameter_names(pnh);
    std::string text;
    for (const std::string& name : vkt::ros::parameter_names())
      if (param_text(pnh, name, text)) parameters.emplace_back(name, text);
    pnh.param("queue_size", queue_size, queue_size);
    if (queue_size < 1) throw std::invalid_argument("queue_size: must be >= 1");
    pnh.param("latency_csv", latency_csv, latency_csv);
    Node node(nh, pnh, parameters, queue_size, latency_csv);
    ::ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("vkterrain_node: error: %s", e.what());  // one line, on stderr and /rosout
    return 1;
  }
  return 0;
}
