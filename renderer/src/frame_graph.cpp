#include "hm/renderer/frame_graph.h"

#include <algorithm>
#include <set>

namespace hm::renderer {

const rhi::Texture* TexturePool::acquire(const std::string& name, const rhi::TextureDesc& desc) {
    auto it = textures_.find(name);
    if (it != textures_.end()) {
        const auto& d = it->second->desc();
        if (d.format == desc.format && d.width == desc.width && d.height == desc.height && d.layers == desc.layers &&
            d.mips == desc.mips && d.usage == desc.usage && d.type == desc.type)
            return it->second.get();
        textures_.erase(it);  // size or format changed (resize, quality setting)
    }
    rhi::TextureDesc named = desc;
    named.name = name;
    auto tex = device_.create_texture(named);
    const rhi::Texture* raw = tex.get();
    textures_[name] = std::move(tex);
    return raw;
}

void TexturePool::release_unused(const std::vector<std::string>& used) {
    for (auto it = textures_.begin(); it != textures_.end();)
        it = std::find(used.begin(), used.end(), it->first) == used.end() ? textures_.erase(it) : std::next(it);
}

const rhi::Texture* TexturePool::find(const std::string& name) const {
    auto it = textures_.find(name);
    return it == textures_.end() ? nullptr : it->second.get();
}

std::vector<std::string> TexturePool::names() const {
    std::vector<std::string> out;
    for (const auto& [k, v] : textures_) out.push_back(k);
    return out;
}

FgTexture FrameGraph::import(const std::string& name, const rhi::Texture& texture) {
    resources_.push_back({name, std::nullopt, &texture, false, false});
    return {uint32_t(resources_.size() - 1)};
}

void FrameGraph::mark_output(FgTexture t) { resources_.at(t.index).output = true; }

void FrameGraph::add_pass(const std::string& name, PassKind kind, PassNeed need, const SetupFn& setup, RecordFn record,
                          bool forced) {
    passes_.push_back({name, kind, std::move(need), forced, {}, std::move(record), false});
    PassBuilder b(*this, passes_.size() - 1);
    setup(b);
}

const std::vector<PassReport>& FrameGraph::compile() {
    // Backwards: a pass lives if its condition holds (or it is forced) and something live
    // needs what it writes; then what it reads (non-optionally) becomes needed.
    std::set<uint32_t> needed;
    for (uint32_t i = 0; i < resources_.size(); ++i)
        if (resources_[i].output) needed.insert(i);
    std::vector<std::string> culled_reason(passes_.size());
    for (size_t p = passes_.size(); p-- > 0;) {
        Pass& pass = passes_[p];
        const bool wanted = pass.need.needed || pass.forced;
        bool feeds = false;
        for (const auto& u : pass.uses)
            if (u.kind != Use::Read && needed.count(u.texture.index)) feeds = true;
        if (!wanted) {
            culled_reason[p] = pass.need.reason;
            continue;
        }
        if (!feeds) {
            culled_reason[p] = "nothing that reaches the output reads what it writes";
            continue;
        }
        pass.live = true;
        for (const auto& u : pass.uses) {
            const bool loads = u.kind == Use::Write;  // writing an existing texture reads it first
            // Optional reads keep the producer too; optional only means the consumer copes
            // when the producer is culled by its own condition.
            if (u.kind == Use::Read || loads) needed.insert(u.texture.index);
        }
    }
    // Forwards: mark produced resources, allocate them.
    std::vector<std::string> used_names;
    for (auto& pass : passes_) {
        if (!pass.live) continue;
        for (const auto& u : pass.uses) {
            Resource& r = resources_[u.texture.index];
            if (u.kind != Use::Read) r.produced = true;
            if (r.desc && !r.texture && (u.kind == Use::Create)) r.texture = pool_.acquire(r.name, *r.desc);
            if (r.desc) used_names.push_back(r.name);
        }
    }
    pool_.release_unused(used_names);
    report_.clear();
    for (size_t p = 0; p < passes_.size(); ++p)
        report_.push_back({passes_[p].name, passes_[p].live,
                           passes_[p].live ? (passes_[p].need.needed ? passes_[p].need.reason : "forced on (" + passes_[p].need.reason + ")")
                                           : culled_reason[p]});
    return report_;
}

void FrameGraph::execute(rhi::CommandList& cmd) {
    for (size_t p = 0; p < passes_.size(); ++p) {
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
                    case Use::Storage: break;
                }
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
    graph_.resources_.push_back({name, desc, nullptr, false, false});
    FgTexture t{uint32_t(graph_.resources_.size() - 1)};
    graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Create, FrameGraph::Use::Color, false, clear});
    return t;
}

FgTexture PassBuilder::create_depth(const std::string& name, const rhi::TextureDesc& desc, float clear) {
    graph_.resources_.push_back({name, desc, nullptr, false, false});
    FgTexture t{uint32_t(graph_.resources_.size() - 1)};
    graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Create, FrameGraph::Use::Depth, false, {clear, 0, 0, 0}});
    return t;
}

FgTexture PassBuilder::create_layered_depth(const std::string& name, const rhi::TextureDesc& desc) {
    graph_.resources_.push_back({name, desc, nullptr, false, false});
    FgTexture t{uint32_t(graph_.resources_.size() - 1)};
    graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Create, FrameGraph::Use::Depth, false, {0, 0, 0, 0}, UINT32_MAX});
    return t;
}

void PassBuilder::write_color(FgTexture t) { graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Write, FrameGraph::Use::Color}); }
void PassBuilder::write_depth(FgTexture t) { graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Write, FrameGraph::Use::Depth}); }
void PassBuilder::read_depth_attachment(FgTexture t) {
    graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Write, FrameGraph::Use::DepthReadOnly});
}
void PassBuilder::sample(FgTexture t, bool optional) {
    graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Read, FrameGraph::Use::Sampled, optional});
}
void PassBuilder::storage(FgTexture t) { graph_.passes_[pass_].uses.push_back({t, FrameGraph::Use::Write, FrameGraph::Use::Storage}); }

const rhi::Texture* PassContext::texture(FgTexture t) const {
    if (!t.valid()) return nullptr;
    const auto& r = graph_.resources_.at(t.index);
    if (r.desc && !r.produced) return nullptr;  // its producer was culled
    return r.texture;
}

void PassContext::begin_depth_layer(rhi::CommandList& cmd, FgTexture t, uint32_t layer, const std::string& label) const {
    cmd.begin_render_pass({.depth = rhi::DepthAttachment{.texture = texture(t), .layer = layer, .load = rhi::LoadOp::Clear, .clear = 0.0f},
                           .name = label});
}

}  // namespace hm::renderer
