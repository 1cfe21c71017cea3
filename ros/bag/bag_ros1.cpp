// SPDX-License-Identifier: Apache-2.0
// bag_ros1.h through librosbag; built as C++17 (ROS 1's message headers need it).
#include "ros/bag/bag_ros1.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <set>
#include <stdexcept>

#include "ros/ros1/cloud2_msg.h"
#include "ros/ros1/transform_msg.h"

namespace vkt::ros {
// A PointCloud2 record read as its header alone (frame, stamp, seq): what classify BAG
// --temporal needs for a cloud's pose, without deserialising and copying its points, which
// read_job_scan then reads once for the classifier.
struct CloudHeaderOnly {
  std_msgs::Header header;
};
}  // namespace vkt::ros

namespace ros::message_traits {  // the record's type is PointCloud2: librosbag checks the MD5
template <>
struct MD5Sum<vkt::ros::CloudHeaderOnly> {
  static const char* value() { return MD5Sum<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const vkt::ros::CloudHeaderOnly&) { return value(); }
};
template <>
struct DataType<vkt::ros::CloudHeaderOnly> {
  static const char* value() { return DataType<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const vkt::ros::CloudHeaderOnly&) { return value(); }
};
template <>
struct Definition<vkt::ros::CloudHeaderOnly> {
  static const char* value() { return Definition<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const vkt::ros::CloudHeaderOnly&) { return value(); }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<vkt::ros::CloudHeaderOnly> {  // the header leads the record; the rest is left
  template <typename Stream>
  static void read(Stream& stream, vkt::ros::CloudHeaderOnly& m) {
    stream.next(m.header);
  }
};
}  // namespace ros::serialization

namespace vkt::ros {
namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";

template <typename F>
auto bag_call(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(e.what());
  } catch (const ::ros::Exception& e) {  // a record that does not deserialise
    throw std::runtime_error(e.what());
  }
}

}  // namespace

Cloud2View BagCloud::view() const {
  Cloud2View v;
  v.height = height;
  v.width = width;
  v.point_step = point_step;
  v.row_step = row_step;
  v.is_bigendian = is_bigendian;
  v.fields = fields.data();
  v.field_count = fields.size();
  v.data = data.data();
  v.size = data.size();
  return v;
}

struct BagCloudReader::Impl {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  std::vector<rosbag::MessageInstance> messages;
};

BagCloudReader::BagCloudReader(const std::string& path, const std::string& topic)
    : impl_(std::make_unique<Impl>()) {
  bag_call([&] {
    impl_->bag.open(path, rosbag::bagmode::Read);
    impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& m : *impl_->view) impl_->messages.push_back(m);
    return 0;
  });
}

BagCloudReader::~BagCloudReader() = default;

size_t BagCloudReader::size() const { return impl_->messages.size(); }

std::string BagCloudReader::datatype(size_t k) const { return impl_->messages.at(k).getDataType(); }

void BagCloudReader::read(size_t k, BagCloud& out) const {
  sensor_msgs::PointCloud2::ConstPtr msg =
      bag_call([&] { return impl_->messages.at(k).instantiate<sensor_msgs::PointCloud2>(); });
  if (!msg) throw std::runtime_error(std::string("not a ") + kCloudType);
  out.frame = msg->header.frame_id;
  out.stamp_s = msg->header.stamp.toSec();
  out.stamp_sec = msg->header.stamp.sec;
  out.stamp_nsec = msg->header.stamp.nsec;
  out.seq = msg->header.seq;
  out.height = msg->height;
  out.width = msg->width;
  out.point_step = msg->point_step;
  out.row_step = msg->row_step;
  out.is_bigendian = msg->is_bigendian != 0;
  fields_of(*msg, out.fields);
  out.data = msg->data;
}

void BagCloudReader::read_header(size_t k, BagCloud& out) const {
  boost::shared_ptr<CloudHeaderOnly> msg =
      bag_call([&] { return impl_->messages.at(k).instantiate<CloudHeaderOnly>(); });
  if (!msg) throw std::runtime_error(std::string("not a ") + kCloudType);
  out.frame = msg->header.frame_id;
  out.stamp_s = msg->header.stamp.toSec();
  out.stamp_sec = msg->header.stamp.sec;
  out.stamp_nsec = msg->header.stamp.nsec;
  out.seq = msg->header.seq;
}

std::vector<std::string> bag_cloud_topics(const std::string& path) {
  return bag_call([&] {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View all(bag);
    std::set<std::string> topics;
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      if (c->datatype == kCloudType) topics.insert(c->topic);
    return std::vector<std::string>(topics.begin(), topics.end());
  });
}

struct BagTransforms::Impl {
  std::unique_ptr<tf2::BufferCore> buffer;
  size_t messages = 0;
};

BagTransforms::BagTransforms(const std::string& path) : impl_(std::make_unique<Impl>()) {
  bag_call([&] {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
    // tf2 drops what is older than its cache time before the newest stamp: keep the whole bag.
    const ::ros::Duration span =
        view.size() ? view.getEndTime() - view.getBeginTime() : ::ros::Duration(0);
    impl_->buffer = std::make_unique<tf2::BufferCore>(span + ::ros::Duration(60));
    for (const rosbag::MessageInstance& m : view) {
      tf2_msgs::TFMessage::ConstPtr tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf) continue;  // another type on /tf: not ours to read
      const bool is_static = m.getTopic() == "/tf_static";
      for (const geometry_msgs::TransformStamped& t : tf->transforms)
        impl_->buffer->setTransform(t, "bag", is_static);
      ++impl_->messages;
    }
    return 0;
  });
}

BagTransforms::~BagTransforms() = default;

size_t BagTransforms::messages() const { return impl_->messages; }

bool BagTransforms::lookup(const std::string& target, const std::string& source, uint32_t sec,
                           uint32_t nsec, RigidTransform& out, std::string& why) const {
  try {
    rigid_transform_of(
        impl_->buffer->lookupTransform(target, source, ::ros::Time(sec, nsec)).transform, out);
    return true;
  } catch (const tf2::TransformException& e) {
    why = e.what();
    return false;
  }
}

struct BagCloudWriter::Impl {
  rosbag::Bag bag;
  sensor_msgs::PointCloud2 msg;  // reused
  tf2_msgs::TFMessage tf;        // the same
};

BagCloudWriter::BagCloudWriter(const std::string& path) : impl_(std::make_unique<Impl>()) {
  bag_call([&] {
    impl_->bag.open(path, rosbag::bagmode::Write);
    return 0;
  });
}

BagCloudWriter::~BagCloudWriter() = default;

void BagCloudWriter::write(const std::string& topic, const BagCloud& c) {
  sensor_msgs::PointCloud2& m = impl_->msg;
  m.header.frame_id = c.frame;
  m.header.stamp = ::ros::Time(c.stamp_s);
  m.header.seq = c.seq;
  m.height = c.height;
  m.width = c.width;
  m.point_step = c.point_step;
  m.row_step = c.row_step;
  m.is_bigendian = c.is_bigendian;
  m.is_dense = true;
  set_fields(m, c.fields.data(), c.fields.size());
  m.data = c.data;
  bag_call([&] {
    impl_->bag.write(topic, m.header.stamp, m);
    return 0;
  });
}

void BagCloudWriter::write_tf(const std::string& parent, const std::string& child, double stamp_s,
                              const RigidTransform& t) {
  tf2_msgs::TFMessage& m = impl_->tf;
  m.transforms.resize(1);
  geometry_msgs::TransformStamped& s = m.transforms[0];
  s.header.frame_id = parent;
  s.header.stamp = ::ros::Time(stamp_s);
  s.child_frame_id = child;
  s.transform.translation.x = t.translation[0];
  s.transform.translation.y = t.translation[1];
  s.transform.translation.z = t.translation[2];
  s.transform.rotation.x = t.rotation[0];
  s.transform.rotation.y = t.rotation[1];
  s.transform.rotation.z = t.rotation[2];
  s.transform.rotation.w = t.rotation[3];
  bag_call([&] {
    impl_->bag.write("/tf", s.header.stamp, m);
    return 0;
  });
}

void BagCloudWriter::close() {
  bag_call([&] {
    impl_->bag.close();
    return 0;
  });
}

}  // namespace vkt::ros
