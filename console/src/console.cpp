#include "console/console.h"

#include <signal.h>

#include <algorithm>
#include <functional>
#include <iostream>
#include <random>
#include <thread>
#include <tuple>

#include "cell_session.h"
#include "console/json_text.h"
#include "execution/controller.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "operator_seat.h"

// Last: it brings cpp-httplib's <resolv.h>, whose _res macro breaks Eigen's headers included after it.
#include "http_server.h"

namespace cellplan::console {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void reply(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(jsonText(body), "application/json");
}

void refuse(httplib::Response& res, int status, const std::string& why) { reply(res, status, {{"error", why}}); }

// Sent as it is. The Debian build of cpp-httplib brotli-compresses set_content bodies at quality
// 11, which took 3.6 s for the page's 600 kB script (measured); a sized content provider is not
// compressed, and on a loopback or cell network there is nothing to gain from compressing.
void sendPlain(httplib::Response& res, std::string body, const std::string& type) {
  auto data = std::make_shared<const std::string>(std::move(body));
  res.set_content_provider(data->size(), type, [data](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
    return sink.write(data->data() + offset, length);
  });
}

std::string sessionOf(const httplib::Request& req) { return req.get_header_value("X-Cellplan-Session"); }

// Copies, comparisons and dumps of a json value recurse once per level of nesting: a body of
// 64 kB of brackets would overflow the stack. The page's requests nest three levels deep.
constexpr int kMaxNesting = 64;

int nestingOf(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // an escaped character, perhaps a quote
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

json bodyOf(const httplib::Request& req) {
  if (req.body.empty()) return json::object();
  if (nestingOf(req.body) > kMaxNesting)
    throw geometry::InputError("the request body nests deeper than " + std::to_string(kMaxNesting) + " levels");
  json body = json::parse(req.body, nullptr, false);
  if (body.is_discarded() || !body.is_object()) throw geometry::InputError("the request body is not a JSON object");
  return body;
}

// The body's string `key`, or InputError saying what was expected.
std::string stringField(const json& body, const char* key, const std::string& expected) {
  if (!body.contains(key) || !body.at(key).is_string()) throw geometry::InputError("expected " + expected);
  return body.at(key).get<std::string>();
}

// The operator's target: the point on a support surface, the yaw and the face down, checked as
// the planner's own target syntax checks them.
planning::PlacementTarget targetOf(const json& body) {
  const json& t = body.contains("target") ? body.at("target") : json();
  if (!t.is_object())
    throw geometry::InputError("expected {\"target\": {\"surface\", \"x\", \"y\", \"yaw_deg\"?, \"down\"?}}");
  // limit: metres for x and y (a cell is not 100 m across), degrees for the yaw.
  const auto number = [&](const char* key, double limit) {
    if (!t.contains(key) || !t.at(key).is_number())
      throw geometry::InputError(std::string("target: '") + key + "' must be a number");
    const double v = t.at(key).get<double>();
    if (!std::isfinite(v) || std::abs(v) > limit)
      throw geometry::InputError(std::string("target: '") + key + "' is out of range");
    return v;
  };
  if (t.contains("surface") && !t.at("surface").is_string())
    throw geometry::InputError("target: 'surface' must be a surface id (a string)");
  const std::string surface = t.value("surface", std::string("table"));
  for (const char c : surface)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-')
      throw geometry::InputError("target: surface '" + surface.substr(0, 64) + "' is not a surface id");
  std::ostringstream spec;
  spec.precision(17);
  spec << "surface=" << surface << ",x=" << number("x", 100) << ",y=" << number("y", 100);
  if (t.contains("yaw_deg") && !t.at("yaw_deg").is_null()) spec << ",yaw=" << number("yaw_deg", 360);
  if (t.contains("down") && !t.at("down").is_null()) {
    if (!t.at("down").is_string()) throw geometry::InputError("target: 'down' must be one of +x -x +y -y +z -z");
    const std::string down = t.at("down").get<std::string>();
    if (down.size() > 2) throw geometry::InputError("target: 'down' must be one of +x -x +y -y +z -z");
    spec << ",down=" << down;
  }
  return planning::parsePlacementTarget(spec.str());
}

const char* toString(CellSession::Stopped stopped) {
  switch (stopped) {
    case CellSession::Stopped::kNothingRunning:
      return "nothing was running";
    case CellSession::Stopped::kBeforeMoving:
      return "stopped before it moved";
    case CellSession::Stopped::kConfirmed:
      break;
  }
  return "stopped: the controller confirmed the emergency stop and the arms stand still";
}

std::string newSessionId() {
  std::random_device device;
  std::ostringstream s;
  for (int i = 0; i < 4; ++i) s << std::hex << device();
  return s.str();
}

}  // namespace

int runConsole(const ConsoleOptions& options) {
  if (!fs::exists(options.web / "index.html") || !fs::exists(options.web / "app.js"))
    throw geometry::InputError(options.web.string() +
                               ": the console's page is not built (scripts/setup.sh installs its npm "
                               "packages, the build bundles it)");
  // SIGINT and SIGTERM end the server: taken by this thread (blocked before any other thread
  // starts, so that all inherit the mask), not by a handler that could interrupt it anywhere.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  CellSession session(options);
  OperatorSeat seat;

  std::cerr << "cellplan ui: perceiving " << options.dataset << "\n";
  session.perceive(options.dataset);
  session.waitForJob();
  const json first = session.status();
  if (first.at("job").at("state") == "failed")
    throw geometry::InputError(options.dataset + ": " + first.at("job").at("error").get<std::string>());

  HttpServer server(options.max_body);
  // The page's three files, read once: nothing else on disk is served. Tagged by their content,
  // so a browser revalidates its copy and keeps its compiled script (a new tab then loads faster).
  for (const auto& [path, file, type] :
       {std::tuple{"/", "index.html", "text/html"}, std::tuple{"/index.html", "index.html", "text/html"},
        std::tuple{"/app.js", "app.js", "text/javascript"}, std::tuple{"/style.css", "style.css", "text/css"}}) {
    std::string body = geometry::readTextFile(options.web / file);
    std::ostringstream tag_text;
    tag_text << '"' << std::hash<std::string>{}(body) << '"';
    const std::string tag = tag_text.str();
    server.Get(path, [body = std::move(body), tag, type = std::string(type)](const httplib::Request& req,
                                                                             httplib::Response& res) {
      res.set_header("ETag", tag);
      res.set_header("Cache-Control", "no-cache");
      if (req.get_header_value("If-None-Match") == tag) {
        res.status = 304;
        return;
      }
      sendPlain(res, body, type);
    });
  }
  // Every handler's exception becomes an answer (json's own errors are std::exceptions: 500).
  server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr error) {
    try {
      std::rethrow_exception(error);
    } catch (const geometry::InputError& e) {
      refuse(res, 400, e.what());
    } catch (const Conflict& e) {
      refuse(res, 409, e.what());
    } catch (const execution::ControllerError& e) {
      refuse(res, 502, std::string("controller: ") + e.what());
    } catch (const std::exception& e) {
      refuse(res, 500, std::string("internal error: ") + e.what());
    } catch (...) {
      refuse(res, 500, "internal error");
    }
  });
  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    if (res.status == 413) return refuse(res, 413, "the request body is too large");
    if (res.status == 404) return refuse(res, 404, "no such page or API: " + req.path.substr(0, 200));
    refuse(res, res.status, "the request was refused");
  });
  // Only requests addressed to this server by a name it answers to: a page elsewhere that gets a
  // browser to send here (DNS rebinding, a cross-site form) is refused, as is a POST from another
  // origin.
  int port = options.port;
  server.setRequestCheck([&](const httplib::Request& req, httplib::Response& res) {
    std::string suffix = std::to_string(port);
    suffix.insert(0, 1, ':');
    const auto ours = [&](const std::string& host) {
      const std::string names[] = {"127.0.0.1", "localhost", "[::1]", options.host};
      return std::any_of(std::begin(names), std::end(names),
                         [&](const std::string& name) { return host == name + suffix; });
    };
    if (!ours(req.get_header_value("Host"))) {
      refuse(res, 403, "this server answers only as http://" + options.host + suffix + "/");
      return httplib::Server::HandlerResponse::Handled;
    }
    const std::string origin = req.get_header_value("Origin");
    if (req.method != "GET" && !origin.empty() && (origin.rfind("http://", 0) != 0 || !ours(origin.substr(7)))) {
      refuse(res, 403, "requests from another site's page are refused");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  // Everything that changes the cell needs the controls.
  const auto operatorOnly = [&](httplib::Server::Handler handler) {
    return [&seat, handler](const httplib::Request& req, httplib::Response& res) {
      if (!seat.holds(sessionOf(req)))
        return refuse(res, 403, "another operator holds the controls: you are watching (take them when they are free)");
      handler(req, res);
    };
  };

  server.Post("/api/hello", [](const httplib::Request&, httplib::Response& res) {
    reply(res, 200, {{"session", newSessionId()}});
  });
  server.Post("/api/control", [&](const httplib::Request& req, httplib::Response& res) {
    if (!seat.take(sessionOf(req))) return refuse(res, 409, "another operator holds the controls");
    reply(res, 200, {{"operator", true}});
  });
  server.Delete("/api/control", [&](const httplib::Request& req, httplib::Response& res) {
    seat.leave(sessionOf(req));
    reply(res, 200, {{"operator", false}});
  });
  server.Get("/api/status", [&](const httplib::Request& req, httplib::Response& res) {
    json status = session.status();
    const bool you = seat.holds(sessionOf(req));
    status["operator"] = {{"you", you}, {"held", you || seat.held()}};
    reply(res, 200, status);
  });
  server.Get("/api/datasets",
             [&](const httplib::Request&, httplib::Response& res) { reply(res, 200, session.datasets()); });
  server.Get("/api/scene", [&](const httplib::Request&, httplib::Response& res) {
    sendPlain(res, session.sceneJson(), "application/json");
  });
  server.Get("/api/cloud", [&](const httplib::Request&, httplib::Response& res) {
    sendPlain(res, session.cloudBytes(), "application/octet-stream");
  });
  server.Get("/api/robot", [&](const httplib::Request&, httplib::Response& res) {
    sendPlain(res, session.robotJson(), "application/json");
  });
  server.Get("/api/plan", [&](const httplib::Request&, httplib::Response& res) {
    const std::string plan = session.planJson();
    if (plan.empty()) return refuse(res, 404, "there is no plan yet");
    sendPlain(res, plan, "application/json");
  });
  server.Get("/api/graph.svg", [&](const httplib::Request&, httplib::Response& res) {
    const std::string svg = session.graphSvg();
    if (svg.empty()) return refuse(res, 404, "there is no graph picture (no plan yet, or graphviz missing)");
    sendPlain(res, svg, "image/svg+xml");
  });
  server.Post(
      "/api/perceive", operatorOnly([&](const httplib::Request& req, httplib::Response& res) {
        session.perceive(stringField(bodyOf(req), "dataset", "{\"dataset\": NAME} with a name from /api/datasets"));
        reply(res, 202, {{"started", "perception"}});
      }));
  server.Post(
      "/api/object", operatorOnly([&](const httplib::Request& req, httplib::Response& res) {
        session.pickObject(stringField(bodyOf(req), "object", "{\"object\": ID} with an id of the scene's objects"));
        reply(res, 202, {{"started", "object"}});
      }));
  server.Post("/api/plan", operatorOnly([&](const httplib::Request& req, httplib::Response& res) {
                session.plan(targetOf(bodyOf(req)));
                reply(res, 202, {{"started", "planning"}});
              }));
  server.Post("/api/execute", operatorOnly([&](const httplib::Request& req, httplib::Response& res) {
                const json body = bodyOf(req);
                if (body.contains("resume") && !body.at("resume").is_boolean())
                  throw geometry::InputError("'resume' must be true or false");
                session.execute(body.value("resume", false));
                reply(res, 202, {{"started", "execution"}});
              }));
  // Anyone watching may stop the robot. "stopped" is said only when it is so: otherwise 504 (the
  // controller could not be told or did not answer) or 502 (it answered, but not that the arms
  // stand still), with the reason.
  server.Post("/api/stop", [&](const httplib::Request&, httplib::Response& res) {
    try {
      const CellSession::Stopped stopped = session.stop();
      reply(res, 200, {{"stopped", stopped != CellSession::Stopped::kNothingRunning}, {"message", toString(stopped)}});
    } catch (const std::exception& e) {  // the controller's error, or an answer that is not what it should be
      const auto* controller = dynamic_cast<const execution::ControllerError*>(&e);
      refuse(res, controller && controller->code() == execution::ControllerError::kConnection ? 504 : 502,
             std::string("stop NOT confirmed: ") + e.what());
    }
  });

  const int bound = server.listenOn(options.host, port);
  if (bound < 0)
    throw geometry::InputError("cannot listen on " + options.host + ":" + std::to_string(port) + " (in use?)");
  port = bound;
  std::thread listener([&] { server.listen_after_bind(); });
  std::cout << "cellplan ui: serving http://" << options.host << ":" << port << "/" << std::endl;
  int signal = 0;
  sigwait(&signals, &signal);
  // The robot is stopped, and the stop confirmed, before the console goes: a console that ends
  // mid-execution must not leave the arms moving. Exit 1 when it could not be confirmed.
  std::cerr << "cellplan ui: stopping\n";
  int status = 0;
  try {
    std::cerr << "cellplan ui: " << toString(session.stop()) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cellplan ui: stop NOT confirmed: " << e.what() << "\n";
    status = 1;
  }
  server.stop();
  listener.join();
  return status;
}

}  // namespace cellplan::console
