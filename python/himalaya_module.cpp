// _himalaya: the Python binding of the warm renderer (hm/frontend/batch.h), wrapped by the pure-Python
// package himalaya (python/himalaya/__init__.py). A job's options arrive as a JSON object, read
// by the same code as a line of hm_render --jobs, so Python keywords are hm_render's options.
// Errors: bad options raise UsageError (a ValueError), everything else RenderError (a
// RuntimeError), each with the renderer's message.
#include <cstring>
#include <memory>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "hm/frontend/batch.h"
#include "hm/frontend/options.h"

namespace py = pybind11;
using namespace hm;

namespace {

class PyScene {
public:
    frontend::LoadedScene scene;
    frontend::Options options;  // what it was loaded with (scene, environment, scene options)
};

class PyRenderer {
public:
    // `device_json`: the process options (backend, gl-context, adapter, validation) as JSON.
    PyRenderer(const std::string& device_json, uint64_t cache_mib) {
        const frontend::Options device = parse(device_json, "Renderer()", true);
        frontend::CacheLimits limits;
        limits.scene_bytes = limits.environment_bytes = cache_mib << 20;
        py::gil_scoped_release unlocked;
        warm_ = std::make_unique<frontend::WarmRenderer>(frontend::device_desc(device), limits);
        device_ = device;
    }

    std::shared_ptr<PyScene> load(const std::string& job_json) {
        auto s = std::make_shared<PyScene>();
        s->options = parse(job_json, "load()", false);
        py::gil_scoped_release unlocked;
        s->scene = warm_->load(frontend::render_request(s->options).scene);
        return s;
    }

    py::tuple render(const std::string& job_json, const std::shared_ptr<PyScene>& scene, bool hdr) {
        const frontend::RenderRequest job = frontend::render_request(parse(job_json, "render()", false, scene ? &scene->options : nullptr));
        frontend::Rendered r;
        {
            py::gil_scoped_release unlocked;
            r = scene ? warm_->render(scene->scene, job, hdr) : warm_->render(job, hdr);
        }
        py::array_t<uint8_t> display({size_t(r.height), size_t(r.width), size_t(4)});
        std::memcpy(display.mutable_data(), r.rgba8.data(), r.rgba8.size());
        py::object linear = py::none();
        if (hdr) {
            const rhi::Texture* t = warm_->renderer().hdr();
            py::array_t<float> a({size_t(t->height()), size_t(t->width()), size_t(4)});
            std::memcpy(a.mutable_data(), r.hdr_rgba.data(), r.hdr_rgba.size() * sizeof(float));
            linear = a;
        }
        py::dict info;
        info["warnings"] = r.warnings;
        info["scene_cached"] = r.scene_cached;
        info["triangles"] = r.triangles;
        info["ms"] = py::dict(py::arg("load") = r.load_ms, py::arg("upload") = r.upload_ms, py::arg("render") = r.render_ms,
                              py::arg("readback") = r.readback_ms);
        py::list passes;
        for (const auto& p : r.frame.passes) passes.append(py::make_tuple(p.name, p.ran, p.reason));
        info["passes"] = passes;
        return py::make_tuple(display, linear, info);
    }

    // One line of a job list, rendered and written like hm_render --jobs does: the manifest record.
    std::string run_job(const std::string& job_json, const std::string& where) {
        std::string id = where;
        frontend::Job job;
        job.where = where;
        const auto words = frontend::job_words(job_json, where, &id);
        try {
            job.request = frontend::render_request(frontend::job_options(words, device_));
        } catch (const frontend::UsageError& e) {
            throw frontend::UsageError(where + ": " + e.what());  // as hm_render --jobs says it
        }
        job.id = id;
        py::gil_scoped_release unlocked;
        return frontend::run_job(*warm_, job).to_json();
    }

    py::dict device() {
        const auto& i = warm_->device().info();
        py::dict d;
        d["backend"] = rhi::to_string(i.backend);
        d["name"] = i.device_name;
        d["api_version"] = i.api_version;
        d["driver"] = i.driver;
        d["context"] = i.context;
        return d;
    }

    std::string cache_summary() const { return warm_->cache_summary(); }

private:
    // The JSON object's words over the device's options; `process` true for the constructor
    // (only process options), false for a job (no process option; with a scene handle, not
    // the scene's own options either).
    frontend::Options parse(const std::string& json, const std::string& where, bool process,
                            const frontend::Options* loaded = nullptr) const {
        const auto words = frontend::job_words(json, where, nullptr, process);
        if (loaded) {
            for (const char* k : {"--scene", "--env", "--memory-budget", "--variant", "--bc5-normals", "--anisotropy"})
                for (const auto& w : words)
                    if (w == k)
                        throw frontend::UsageError(where + ": " + std::string(k + 2) +
                                                   " belongs to the scene handle (given to load()), not to render()");
            frontend::Options base = *loaded;
            return frontend::job_options(words, base);
        }
        return frontend::job_options(words, process ? frontend::Options{} : device_);
    }

    frontend::Options device_;
    std::unique_ptr<frontend::WarmRenderer> warm_;
};

}  // namespace

PYBIND11_MODULE(_himalaya, m) {
    m.doc() = "Himalaya's warm renderer (hm/frontend/batch.h); use the himalaya package, not this module";
    static py::exception<frontend::UsageError> usage(m, "UsageError", PyExc_ValueError);
    static py::exception<std::exception> render_error(m, "RenderError", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const frontend::UsageError& e) {
            PyErr_SetString(usage.ptr(), e.what());
        } catch (const py::error_already_set&) {
            throw;
        } catch (const py::builtin_exception&) {
            throw;
        } catch (const std::exception& e) {
            PyErr_SetString(render_error.ptr(), e.what());
        }
    });
    py::class_<PyScene, std::shared_ptr<PyScene>>(m, "Scene")
        .def_property_readonly("path", [](const PyScene& s) { return s.options.scene; })
        .def_property_readonly("warnings", [](const PyScene& s) { return s.scene.warnings; })
        .def("__repr__", [](const PyScene& s) { return "<himalaya.Scene '" + s.options.scene + "'>"; });
    py::class_<PyRenderer>(m, "Renderer")
        .def(py::init<const std::string&, uint64_t>(), py::arg("device_json"), py::arg("cache_mib"))
        // A scene handle keeps its renderer (and so the device) alive.
        .def("load", &PyRenderer::load, py::arg("job_json"), py::keep_alive<0, 1>())
        .def("render", &PyRenderer::render, py::arg("job_json"), py::arg("scene"), py::arg("hdr"))
        .def("run_job", &PyRenderer::run_job, py::arg("job_json"), py::arg("where"))
        .def("device", &PyRenderer::device)
        .def("cache_summary", &PyRenderer::cache_summary);
}
