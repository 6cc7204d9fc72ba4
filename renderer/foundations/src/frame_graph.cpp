#include "hm/renderer/frame_graph.h"

#include <algorithm>
#include <set>

namespace hm::renderer {

PooledTexture TexturePool::acquire(const std::string& name, const rhi::TextureDesc& desc) {
    auto it = textures_.find(name);
    if (it != textures_.end()) {
        const auto& d = it->second.texture->desc();
        if (d.format == desc.format && d.width == desc.width && d.height == desc.height && d.layers == desc.layers && d.mips == desc.mips &&
            d.usage == desc.usage && d.type == desc.type && d.samples == desc.samples)
            return {it->second.texture.get(), it->second.generation};
        textures_.erase(it);  // size or format changed (resize, quality setting)
    }
    rhi::TextureDesc named = desc;
    named.name = name;
    Entry& e = textures_[name];
    e.texture = device_.create_texture(named);
    e.generation = new_generation();
    return {e.texture.get(), e.generation};
}

void TexturePool::release_unused(const std::vector<std::string>& used) {
    for (auto it = textures_.begin(); it != textures_.end();)
        it = std::find(used.begin(), used.end(), it->first) == used.end() ? textures_.erase(it) : std::next(it);
}

const rhi::Texture* TexturePool::find(const std::string& name) const {
    auto it = textures_.find(name);
    return it == textures_.end() ? nullptr : it->second.texture.get();
}

std::vector<std::string> TexturePool::names() const {
    std::vector<std::string> out;
    for (const auto& [k, v] : textures_) out.push_back(k);
    return out;
}

bool FgPassHandle::ran() const {
    if (!graph_) throw rhi::Error("frame graph: ran() of an empty pass handle; use the handle add_pass returned");
    return graph_->ran(index_);
}

const std::string& FgPassHandle::name() const {
    if (!graph_) throw rhi::Error("frame graph: name() of an empty pass handle; use the handle add_pass returned");
    return graph_->passes_[index_].name;
}

FgTexture FrameGraph::import(const std::string& name, const rhi::Texture& texture, uint64_t generation) {
    resources_.push_back({name, std::nullopt, &texture, generation, {UINT32_MAX}, false});
    return {uint32_t(resources_.size() - 1), 0};
}

FgBuffer FrameGraph::import_buffer(const std::string& name, const rhi::Buffer&) {
    // Nothing to allocate or declare to the RHI: only versions (culling and order) are kept.
    resources_.push_back({name, std::nullopt, nullptr, kUntracked, {UINT32_MAX}, false});
    return {uint32_t(resources_.size() - 1), 0};
}

void FrameGraph::mark_output(FgTexture t) {
    if (!t.valid() || t.index >= resources_.size()) throw rhi::Error("frame graph: mark_output() of an invalid texture handle");
    outputs_.push_back(t);
}

uint32_t FrameGraph::new_pass(const std::string& name, PassKind kind, PassNeed need, std::shared_ptr<void> data, RecordFn record) {
    if (compiled_) throw rhi::Error("frame graph: add_pass('" + name + "') after compile(); build a new graph for the next frame");
    passes_.push_back({name, kind, std::move(need), std::move(data), std::move(record), {}, false});
    return uint32_t(passes_.size() - 1);
}

void FrameGraph::require_newest(FgTexture t, uint32_t pass, const char* what) const {
    const std::string who = pass == UINT32_MAX ? std::string("mark_output()") : "pass '" + passes_[pass].name + "'";
    if (!t.valid() || t.index >= resources_.size()) throw rhi::Error("frame graph: " + who + " " + what + " an invalid texture handle");
    const Resource& r = resources_[t.index];
    const uint32_t newest = uint32_t(r.writers.size() - 1);
    if (t.version == newest) return;
    if (t.version > newest)
        throw rhi::Error("frame graph: " + who + " " + what + " version " + std::to_string(t.version) + " of '" + r.name +
                         "', which no pass has made");
    const uint32_t writer = r.writers[t.version + 1];
    throw rhi::Error("frame graph: " + who + " " + what + " version " + std::to_string(t.version) + " of '" + r.name + "', but pass '" +
                     passes_[writer].name + "' wrote version " + std::to_string(t.version + 1) +
                     " after it; use the handle that the newest write returned (version " + std::to_string(newest) + ")");
}

FgTexture FrameGraph::create(uint32_t pass, const std::string& name, const rhi::TextureDesc& desc, Use use) {
    resources_.push_back({name, desc, nullptr, kUntracked, {pass}, false});
    use.texture = {uint32_t(resources_.size() - 1), 0};
    use.kind = Use::Create;
    passes_[pass].uses.push_back(use);
    return use.texture;
}

FgTexture FrameGraph::write(uint32_t pass, FgTexture t, Use::Access access) {
    require_newest(t, pass, "writes");
    Resource& r = resources_[t.index];
    auto& uses = passes_[pass].uses;
    if (r.writers.back() == pass) {
        // Declared again by the pass that made this version (a target it creates and binds as
        // storage): the same version, created or written as the first declaration said.
        const auto made =
            std::find_if(uses.begin(), uses.end(), [&](const Use& u) { return u.texture.index == t.index && u.kind != Use::Read; });
        uses.push_back({t, made->kind, access});
        return t;
    }
    r.writers.push_back(pass);
    const FgTexture next{t.index, uint32_t(r.writers.size() - 1)};
    uses.push_back({next, Use::Write, access});
    return next;
}

void FrameGraph::read(uint32_t pass, FgTexture t, Use::Access access, bool optional) {
    require_newest(t, pass, "reads");
    passes_[pass].uses.push_back({t, Use::Read, access, optional});
}

bool FrameGraph::ran(uint32_t pass) const {
    if (!compiled_) throw rhi::Error("frame graph: whether pass '" + passes_[pass].name + "' ran is known only after compile()");
    return passes_[pass].live;
}

const std::vector<PassReport>& FrameGraph::compile() {
    if (compiled_) throw rhi::Error("frame graph: compile() twice; build a new graph for the next frame");
    for (FgTexture t : outputs_) require_newest(t, UINT32_MAX, "marks as an output");
    // Backwards over (texture, version): a pass lives if its condition holds (or a test forced
    // it) and something live needs a version it makes; then what it reads (non-optionally too)
    // and the versions its writes load become needed.
    using Version = std::pair<uint32_t, uint32_t>;
    const auto version = [](const Use& u) { return Version{u.texture.index, u.texture.version}; };
    const auto loaded = [](const Use& u) { return Version{u.texture.index, u.texture.version - 1}; };
    std::set<Version> needed;
    for (FgTexture t : outputs_) needed.insert({t.index, t.version});
    std::vector<std::string> culled_reason(passes_.size());
    for (size_t p = passes_.size(); p-- > 0;) {
        Pass& pass = passes_[p];
        const bool wanted = pass.need.needed || forced_.count(pass.name);
        bool feeds = false;
        for (const auto& u : pass.uses)
            if (u.kind != Use::Read && needed.count(version(u))) feeds = true;
        if (!wanted) {
            culled_reason[p] = pass.need.reason;
            // A write that does not happen leaves the version before it in place: whoever needs
            // the version this pass would have made reads that one.
            for (const auto& u : pass.uses)
                if (u.kind == Use::Write && needed.count(version(u))) needed.insert(loaded(u));
            continue;
        }
        if (!feeds) {
            culled_reason[p] = "nothing that reaches the output reads what it writes";
            continue;
        }
        pass.live = true;
        // Optional reads keep the producer too; optional only means the consumer copes when
        // the producer is culled by its own condition.
        for (const auto& u : pass.uses) {
            if (u.kind == Use::Read) needed.insert(version(u));
            if (u.kind == Use::Write) needed.insert(loaded(u));  // writing an existing texture loads it
        }
    }
    // Forwards: mark created resources, allocate them.
    std::vector<std::string> used_names;
    for (auto& pass : passes_) {
        if (!pass.live) continue;
        for (const auto& u : pass.uses) {
            Resource& r = resources_[u.texture.index];
            if (u.kind == Use::Create) {
                r.produced = true;
                if (r.desc && !r.texture) {
                    const PooledTexture pooled = pool_.acquire(r.name, *r.desc);
                    r.texture = pooled.texture;
                    r.generation = pooled.generation;
                }
            }
            if (r.desc) used_names.push_back(r.name);
        }
    }
    pool_.release_unused(used_names);
    report_.clear();
    for (size_t p = 0; p < passes_.size(); ++p)
        report_.push_back({passes_[p].name, passes_[p].live,
                           passes_[p].live
                               ? (passes_[p].need.needed ? passes_[p].need.reason : "forced on (" + passes_[p].need.reason + ")")
                               : culled_reason[p]});
    compiled_ = true;
    return report_;
}

void FrameGraph::execute(rhi::CommandList& cmd) {
    if (!compiled_) throw rhi::Error("frame graph: execute() before compile()");
    for (uint32_t p = 0; p < passes_.size(); ++p) {
        const Pass& pass = passes_[p];
        if (!pass.live) continue;
        PassContext ctx(*this, p);
        cmd.begin_timer(pass.name);
        cmd.push_label(pass.name);
        const bool layered = std::any_of(pass.uses.begin(), pass.uses.end(), [](const Use& u) {
            return u.kind == Use::Create && u.access == Use::Depth && u.layer == UINT32_MAX;
        });
        if (pass.kind == PassKind::Compute) {
            rhi::ComputePassDesc d{.name = pass.name};
            for (const auto& u : pass.uses) {
                const rhi::Texture* t = ctx.texture(u.texture);
                if (!t) continue;
                (u.access == Use::Storage ? d.storage : d.sampled).push_back(t);
            }
            cmd.begin_compute_pass(d);
            pass.record(cmd, ctx);
            cmd.end_compute_pass();
        } else if (layered) {
            // The pass begins one render pass per layer itself (PassContext::begin_depth_layer).
            pass.record(cmd, ctx);
        } else {
            rhi::RenderPassDesc d{.name = pass.name};
            for (const auto& u : pass.uses) {
                const rhi::Texture* t = ctx.texture(u.texture);
                if (!t) continue;
                const rhi::LoadOp load = u.kind == Use::Create ? rhi::LoadOp::Clear : rhi::LoadOp::Load;
                switch (u.access) {
                    case Use::Color: d.colors.push_back({.texture = t, .load = load, .clear = u.clear}); break;
                    case Use::Depth:
                    case Use::DepthReadOnly: d.depth = rhi::DepthAttachment{.texture = t, .load = load, .clear = u.clear[0]}; break;
                    case Use::Sampled: d.sampled.push_back(t); break;
                    case Use::Storage:
                    case Use::Resolve:
                    case Use::Buffer: break;
                }
            }
            for (const auto& u : pass.uses) {
                if (u.access != Use::Resolve) continue;
                const rhi::Texture* source = resources_[u.source].texture;
                if (d.depth && d.depth->texture == source) d.depth->resolve = ctx.texture(u.texture);
                for (auto& c : d.colors)
                    if (c.texture == source) c.resolve = ctx.texture(u.texture);
            }
            cmd.begin_render_pass(d);
            pass.record(cmd, ctx);
            cmd.end_render_pass();
        }
        cmd.pop_label();
        cmd.end_timer();
    }
}

FgTexture PassBuilder::create_color(const std::string& name, const rhi::TextureDesc& desc, std::array<float, 4> clear) {
    return graph_.create(pass_, name, desc, {.access = FrameGraph::Use::Color, .clear = clear});
}

FgTexture PassBuilder::create_depth(const std::string& name, const rhi::TextureDesc& desc, float clear) {
    return graph_.create(pass_, name, desc, {.access = FrameGraph::Use::Depth, .clear = {clear, 0, 0, 0}});
}

FgTexture PassBuilder::create_layered_depth(const std::string& name, const rhi::TextureDesc& desc) {
    return graph_.create(pass_, name, desc, {.access = FrameGraph::Use::Depth, .layer = UINT32_MAX});
}

FgTexture PassBuilder::create_resolve(FgTexture attachment, const std::string& name, const rhi::TextureDesc& desc) {
    const auto& uses = graph_.passes_[pass_].uses;
    const bool attached = std::any_of(uses.begin(), uses.end(), [&](const FrameGraph::Use& u) {
        return u.texture.index == attachment.index && u.kind != FrameGraph::Use::Read &&
               (u.access == FrameGraph::Use::Color || u.access == FrameGraph::Use::Depth);
    });
    if (!attached)
        throw rhi::Error("frame graph: pass '" + graph_.passes_[pass_].name + "' resolves '" + name +
                         "' from a texture it does not render to; create or write the attachment in the same pass first");
    return graph_.create(pass_, name, desc, {.access = FrameGraph::Use::Resolve, .source = attachment.index});
}

FgBuffer PassBuilder::write_buffer(FgBuffer b) {
    const FgTexture t = graph_.write(pass_, {b.index, b.version}, FrameGraph::Use::Buffer);
    return {t.index, t.version};
}
void PassBuilder::read_buffer(FgBuffer b) { graph_.read(pass_, {b.index, b.version}, FrameGraph::Use::Buffer, false); }

FgTexture PassBuilder::write_color(FgTexture t) { return graph_.write(pass_, t, FrameGraph::Use::Color); }
FgTexture PassBuilder::write_depth(FgTexture t) { return graph_.write(pass_, t, FrameGraph::Use::Depth); }
FgTexture PassBuilder::storage(FgTexture t) { return graph_.write(pass_, t, FrameGraph::Use::Storage); }
void PassBuilder::read_depth_attachment(FgTexture t) { graph_.read(pass_, t, FrameGraph::Use::DepthReadOnly, false); }
void PassBuilder::sample(FgTexture t, bool optional) { graph_.read(pass_, t, FrameGraph::Use::Sampled, optional); }

const rhi::Texture* PassContext::texture(FgTexture t) const {
    if (!t.valid()) return nullptr;
    const auto& r = graph_.resources_.at(t.index);
    if (r.desc && !r.produced) return nullptr;  // its producer was culled
    return r.texture;
}

uint64_t PassContext::generation(FgTexture t) const {
    if (!texture(t)) return 0;
    const auto& r = graph_.resources_[t.index];
    if (r.generation == FrameGraph::kUntracked)
        throw rhi::Error("frame graph: pass '" + graph_.passes_[pass_].name + "' asks the generation of '" + r.name +
                         "', imported without one; give import() a generation (TexturePool::new_generation) to keep a bind group on it");
    return r.generation;
}

void PassContext::begin_depth_layer(rhi::CommandList& cmd, FgTexture t, uint32_t layer, const std::string& label) const {
    cmd.begin_render_pass(
        {.depth = rhi::DepthAttachment{.texture = texture(t), .layer = layer, .load = rhi::LoadOp::Clear, .clear = 0.0f}, .name = label});
}

}  // namespace hm::renderer
