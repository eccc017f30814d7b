#include "sim_bridge/depth_recorder.h"

#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace burrow::sim {

struct DepthRecorder::Images {
  cv::VideoWriter writer;
  cv::Mat scaled;    // CV_8UC1, 255 = nearest
  cv::Mat colour;    // CV_8UC3
  cv::Mat no_depth;  // CV_8UC1 mask of the pixels that read 0
  double counts_to_8bit = 0.0;
};

DepthRecorder::DepthRecorder(const std::string& path, const DepthCamera& camera)
    : images_(std::make_unique<Images>()) {
  const DepthIntrinsics& k = camera.intrinsics();
  images_->writer.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), camera.options().rate_hz,
                       cv::Size(k.width, k.height), true);
  if (!images_->writer.isOpened())
    throw std::runtime_error("--record: OpenCV cannot write an MP4 to '" + path + "'");
  images_->scaled.create(k.height, k.width, CV_8UC1);
  images_->colour.create(k.height, k.width, CV_8UC3);
  images_->no_depth.create(k.height, k.width, CV_8UC1);
  images_->counts_to_8bit = 255.0 / (camera.options().max_range * 1000.0);  // frames are in mm
}

DepthRecorder::~DepthRecorder() = default;

void DepthRecorder::Write(const DepthCamera& camera) {
  const DepthIntrinsics& k = camera.intrinsics();
  // OpenCV only reads the wrapped frame.
  const cv::Mat depth(k.height, k.width, CV_16UC1, const_cast<std::uint16_t*>(camera.depth_mm().data()));
  // Near is bright: 255 - Z * scale, so the colour map puts near obstacles at its warm end.
  depth.convertTo(images_->scaled, CV_8UC1, -images_->counts_to_8bit, 255.0);
  cv::applyColorMap(images_->scaled, images_->colour, cv::COLORMAP_TURBO);
  cv::compare(depth, 0, images_->no_depth, cv::CMP_EQ);
  images_->colour.setTo(cv::Scalar(0, 0, 0), images_->no_depth);
  images_->writer.write(images_->colour);
  ++frames_;
}

}  // namespace burrow::sim
