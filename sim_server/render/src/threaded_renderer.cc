#include "threaded_renderer.h"

#include <memory>

#include "egl_context.h"
#include "gl_scene_renderer.h"

namespace reach::render {

ThreadedRenderer::ThreadedRenderer() {
  std::binary_semaphore ready{0};
  thread_ = std::thread([this, &ready] { run(ready); });
  ready.acquire();
  if (startup_error_) {
    thread_.join();
    std::rethrow_exception(startup_error_);
  }
}

ThreadedRenderer::~ThreadedRenderer() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void ThreadedRenderer::renderInto(std::span<const sim::PosedShape> shapes,
                                  const CameraParams& camera, const sim::Lighting& lighting,
                                  bool with_depth, Image& out) {
  validateCamera(camera);
  validateLighting(lighting);
  Job job;
  job.shapes = shapes;
  job.camera = &camera;
  job.lighting = &lighting;
  job.with_depth = with_depth;
  job.out = &out;
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(&job);
  }
  wake_.notify_one();
  job.done.acquire();
  if (job.error) std::rethrow_exception(job.error);
}

void ThreadedRenderer::run(std::binary_semaphore& ready) {
  std::unique_ptr<EglContext> context;
  std::unique_ptr<GlSceneRenderer> scene;
  try {
    context = std::make_unique<EglContext>();
    context->makeCurrent();
    scene = std::make_unique<GlSceneRenderer>();
    description_ = scene->rendererString() + " (EGL " + context->platform() + ")";
  } catch (...) {
    startup_error_ = std::current_exception();
    scene.reset();
    context.reset();
    ready.release();
    return;
  }
  ready.release();
  for (;;) {
    Job* job = nullptr;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) break;  // stop requested and nothing left to serve
      job = queue_.front();
      queue_.pop_front();
    }
    try {
      scene->render(job->shapes, *job->camera, *job->lighting, job->with_depth, *job->out);
    } catch (...) {
      job->error = std::current_exception();
    }
    job->done.release();
  }
  scene.reset();  // GL objects must go while the context is still current
}

}  // namespace reach::render
