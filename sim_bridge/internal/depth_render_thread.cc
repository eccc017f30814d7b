#include "sim_bridge/internal/depth_render_thread.h"

#include <cerrno>
#include <stdexcept>
#include <utility>

namespace burrow::sim::internal {

DepthRenderThread::DepthRenderThread(SimRobot* robot, Deliver deliver)
    : robot_(robot), deliver_(std::move(deliver)), view_(robot->MakeDepthView()) {
  if (robot->camera() == nullptr) throw std::invalid_argument("DepthRenderThread: the robot has no camera");
  sem_init(&wake_, 0, 0);
  thread_ = std::thread([this] { Run(); });
}

DepthRenderThread::~DepthRenderThread() {
  Stop();
  sem_destroy(&wake_);
}

bool DepthRenderThread::Offer() {
  // Acquire: the render thread's reads of the view happen before this overwrites it.
  if (busy_.load(std::memory_order_acquire)) return false;
  robot_->CaptureDepthView(view_.get());
  busy_.store(true, std::memory_order_release);
  sem_post(&wake_);
  return true;
}

void DepthRenderThread::Stop() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  sem_post(&wake_);
  thread_.join();
}

void DepthRenderThread::Run() {
  // The stop post comes after the post of any frame offered before Stop(), and a pending frame is
  // rendered before the stop flag is looked at: so no offered frame is left undelivered.
  for (;;) {
    while (sem_wait(&wake_) != 0 && errno == EINTR) {
    }
    if (busy_.load(std::memory_order_acquire)) {
      deliver_(robot_->RenderDepth(view_.get()), view_->time);
      busy_.store(false, std::memory_order_release);
    } else if (stop_.load(std::memory_order_acquire)) {
      return;
    }
  }
}

}  // namespace burrow::sim::internal
