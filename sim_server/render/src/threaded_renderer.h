#pragma once
// The Renderer implementation: a render thread owning the EGL context, fed by a job queue.
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <semaphore>
#include <string>
#include <thread>

#include "reach/render/renderer.h"

namespace reach::render {

class ThreadedRenderer final : public Renderer {
 public:
  // Blocks until the render thread has its context; rethrows its failure.
  ThreadedRenderer();
  ~ThreadedRenderer() override;

  using Renderer::renderInto;
  void renderInto(std::span<const sim::PosedShape> shapes, const CameraParams& camera,
                  const sim::Lighting& lighting, bool with_depth, Image& out) override;
  std::string description() const override { return description_; }

 private:
  // Lives on the caller's stack while it waits, so a frame allocates nothing for the handoff.
  struct Job {
    std::span<const sim::PosedShape> shapes;
    const CameraParams* camera = nullptr;
    const sim::Lighting* lighting = nullptr;
    bool with_depth = false;
    Image* out = nullptr;
    std::exception_ptr error;
    std::binary_semaphore done{0};
  };

  void run(std::binary_semaphore& ready);

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job*> queue_;
  bool stop_ = false;
  std::exception_ptr startup_error_;
  std::string description_;
  std::thread thread_;
};

}  // namespace reach::render
