#pragma once
// The operator console (`cellplan ui`): a local web server with the page that shows the perceived
// cell, takes the operator's target placement, plans, animates the plan and executes it on
// hironx-sim. One operator at a time holds the controls; anyone may watch, and anyone may press
// Stop. HTTP API (JSON unless said otherwise; errors are {"error": "..."} with 4xx/5xx):
//
//   POST /api/hello                 -> {session}: the id the page sends as X-Cellplan-Session
//   POST /api/control, DELETE ...   take / give up the controls (409 when another operator has them)
//   GET  /api/status                the job (perceive, plan, execute) and its progress, versions of
//                                   the scene and plan, the execution's step and the robot's links
//   GET  /api/datasets              the recordings under the datasets folder
//   POST /api/perceive {dataset}    perceive a recording (a name under the datasets folder)
//   GET  /api/scene, /api/cloud     the perceived cell; the cloud downsampled for display (float32 xyz)
//   GET  /api/robot                 the robot's collision shapes per link, and its links at rest
//   POST /api/object {object}       move a perceived object (an id of /api/scene's objects) instead of the task's
//   POST /api/plan {target: {surface, x, y, yaw_deg?, down?}}    plan the task to that target
//   GET  /api/plan, /api/graph.svg  the plan with its timeline; the manipulation graph
//   POST /api/execute {resume?}     run the plan (or the rest of it after a stop) on hironx-sim
//   POST /api/stop                  stop both arms at once: {stopped, message} once the controller
//                                   confirmed it (or nothing was running: stopped false); otherwise
//                                   504 (no answer) or 502, "stop NOT confirmed: <reason>"
//
// Mutating requests other than stop need the controls (403 otherwise); while a job runs, others
// get 409. Bodies over max_body bytes get 413, JSON nested deeper than 64 levels 400. A request
// that names another host than this server (127.0.0.1, localhost, [::1] or `host`, with the
// port), or a POST from another origin, gets 403. No client can hold up a Stop: every connection
// has a thread of its own, a request must arrive whole within 2 s of its first byte, an idle
// connection is closed after 2 s, and past 128 connections the one idle the longest gives way.

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "execution/time_parameterization.h"

namespace cellplan::console {

struct ConsoleOptions {
  std::string host = "127.0.0.1";                      // loopback unless told otherwise
  int port = 8080;                                     // 0: any free port
  std::filesystem::path datasets;                      // the only folder recordings are read from
  std::string dataset;                                 // the recording perceived at start (a name under datasets)
  std::filesystem::path task;                          // robot, object, its initial pose: the default task
  std::map<std::string, std::filesystem::path> tasks;  // recording name -> its task
  std::filesystem::path robot;                         // replaces every task's robot (cell.yaml's); empty: theirs
  std::filesystem::path out = "out/ui";                // every perception, plan and execution log is kept here
  std::filesystem::path web;                           // the built page (index.html, app.js)
  std::string robot_at;                                // "auto" for recordings without a camera pose
  double time_scale = 1.0;                             // hironx-sim's speed-up
  std::optional<std::uint64_t> seed;                   // planner seed; default the task's
  std::optional<double> time_limit;                    // planner seconds; default the task's
  execution::TimingOptions timing;                     // the limits the trajectories are timed within
  std::size_t max_body = 64 * 1024;                    // bytes a request body may have
  std::string simulator;                               // the hironx-sim binary
  std::string controller;  // HOST:PORT of a running controller; empty: a hironx-sim of its own
};

// Perceives the start recording, then serves until SIGINT or SIGTERM. Prints
// "cellplan ui: serving http://HOST:PORT/" once ready. Throws InputError for bad options.
int runConsole(const ConsoleOptions& options);

}  // namespace cellplan::console
