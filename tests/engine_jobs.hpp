// An engine's job system as raypick's RP_THREADS_TASKS mode meets it: a fixed set of worker
// threads taking tasks from a queue, the submitting thread helping until its tasks are done.
// Used by the threading tests and the benchmark.
#pragma once

#include <raypick/raypick.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace rptest {

class EngineJobs {
 public:
  explicit EngineJobs(unsigned workers) {
    for (unsigned i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
  }
  ~EngineJobs() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& thread : threads_) thread.join();
  }
  EngineJobs(const EngineJobs&) = delete;
  EngineJobs& operator=(const EngineJobs&) = delete;

  // rp_run_tasks, with the EngineJobs as user_data.
  static void run_tasks(void* user, rp_task_function task, void* task_data, uint32_t count) {
    static_cast<EngineJobs*>(user)->run(task, task_data, count);
  }

  // The threads that ran tasks so far, and how many tasks and calls there were.
  std::set<std::thread::id> task_threads() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return task_threads_;
  }
  uint64_t tasks_run() const { return tasks_run_.load(); }
  uint64_t calls() const { return calls_.load(); }
  std::vector<std::thread::id> worker_ids() const {
    std::vector<std::thread::id> ids;
    for (const std::thread& thread : threads_) ids.push_back(thread.get_id());
    return ids;
  }

 private:
  struct Job {
    rp_task_function task;
    void* data;
    uint32_t count;
    std::atomic<uint32_t> next{0};
    std::atomic<uint32_t> done{0};
  };

  void run(rp_task_function task, void* data, uint32_t count) {
    calls_.fetch_add(1);
    Job job{task, data, count};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.push_back(&job);
    }
    wake_.notify_all();
    for (uint32_t index; (index = job.next.fetch_add(1)) < count;) run_one(job, index);
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [&] { return job.done.load() == job.count; });
    for (auto at = jobs_.begin(); at != jobs_.end(); ++at)
      if (*at == &job) {
        jobs_.erase(at);
        break;
      }
  }

  // Runs task `index` of job. The job outlives it: its submitter waits for every task.
  void run_one(Job& job, uint32_t index) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      task_threads_.insert(std::this_thread::get_id());
    }
    job.task(job.data, index);
    tasks_run_.fetch_add(1);
    if (job.done.fetch_add(1) + 1 == job.count) {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_.notify_all();
    }
  }

  void work() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      Job* job = jobs_.front();
      // Taken under the lock, while the job is queued: its submitter cannot have returned.
      const uint32_t index = job->next.fetch_add(1);
      if (index >= job->count) {  // every task started: the job leaves the queue
        jobs_.pop_front();
        continue;
      }
      lock.unlock();
      run_one(*job, index);
      lock.lock();
    }
  }

  mutable std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::deque<Job*> jobs_;
  bool stopping_ = false;
  std::set<std::thread::id> task_threads_;
  std::atomic<uint64_t> tasks_run_{0}, calls_{0};
  std::vector<std::thread> threads_;
};

// Runs every task on the calling thread, last first: a scheduler that is correct, but serial and
// in an order nothing else uses.
inline void run_tasks_reversed(void*, rp_task_function task, void* task_data, uint32_t count) {
  for (uint32_t i = count; i-- > 0;) task(task_data, i);
}

}  // namespace rptest
