#pragma once
// DepthRenderThread: burrow-sim's camera in real-time mode. Ray casting a frame takes milliseconds
// (424x240: 2-3 ms on the flat floor, 6-18 ms in the pipe), while LowState is due every 2 ms; a
// D435 also delivers its frames asynchronously, with latency, and the robot's LowState never waits
// for it. So the thread that paces the physics only captures the camera's view of a frame instant
// (SimRobot::CaptureDepthView: the poses the rays read and the time, a few kB) and hands it over;
// this thread renders the frame and passes it, with its capture time, to `deliver`.
//
// Handoff: one view buffer and an atomic busy flag. Offer() fills the buffer only while the render
// thread is idle, sets the flag and posts a semaphore (sem_post neither blocks nor allocates); the
// render thread clears the flag once the frame is delivered. While a frame is still rendering,
// Offer() captures nothing and returns false: that frame is skipped (the caller counts it), never
// queued, so a frame is delivered at most one render time after its instant, in capture order.
//
// Threads: the constructor starts the render thread, which keeps the constructing thread's
// scheduling (burrow-sim raises its pacing thread to SCHED_FIFO only after that). While it runs,
// only it renders with the robot's camera and only it calls `deliver`. Offer() is called by one
// (pacing) thread. The robot must not be Reset() while the render thread exists.
//
// Memory model: the view is allocated at construction; Offer() and each render allocate nothing
// (what `deliver` does is its own business).

#include <atomic>
#include <functional>
#include <thread>

#include <semaphore.h>

#include "sim_bridge/internal/mujoco_model.h"
#include "sim_bridge/sim_robot.h"

namespace burrow::sim::internal {

class DepthRenderThread {
 public:
  // Called on the render thread with each rendered frame and its capture time (s, simulated).
  using Deliver = std::function<void(const DepthCamera& camera, double capture_time)>;

  // `robot` (with a camera) must outlive this. Load time only.
  DepthRenderThread(SimRobot* robot, Deliver deliver);
  DepthRenderThread(const DepthRenderThread&) = delete;
  DepthRenderThread& operator=(const DepthRenderThread&) = delete;
  ~DepthRenderThread();

  // Pacing thread: hands the robot's current instant to the render thread; false (nothing
  // captured) if the previous frame is still rendering. Never blocks; real-time safe.
  bool Offer();
  // Renders and delivers a frame still pending, then ends the render thread, so every offered frame
  // has been delivered when it returns. Idempotent; not real-time (waits for the render).
  void Stop();

 private:
  void Run();

  SimRobot* robot_;
  Deliver deliver_;
  DataPtr view_;                   // written by Offer() while idle, read by the render thread while busy
  std::atomic<bool> busy_{false};  // a frame is offered and not yet delivered
  std::atomic<bool> stop_{false};
  sem_t wake_;          // posted once per offered frame and once to stop
  std::thread thread_;  // last: starts after everything above exists
};

}  // namespace burrow::sim::internal
