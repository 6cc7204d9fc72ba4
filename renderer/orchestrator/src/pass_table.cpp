#include "pass_table.h"

#include <algorithm>

namespace hm::renderer {

std::vector<PassReport> raster_report(const std::vector<PassReport>& graph_rows, const FrameInputs& in) {
    std::vector<PassReport> out = graph_rows;
    const auto position = [&out](std::string_view name) {
        return std::find_if(out.begin(), out.end(), [&](const PassReport& r) { return r.name == name; });
    };
    for (size_t i = 0; i < std::size(kPassRows); ++i) {
        const PassRow& row = kPassRows[i];
        if (!row.absent || position(row.name) != out.end()) continue;
        // After the nearest row before it in the table that the report holds (else first).
        auto at = out.begin();
        for (size_t j = i; j-- > 0;)
            if (const auto found = position(kPassRows[j].name); found != out.end()) {
                at = found + 1;
                break;
            }
        out.insert(at, PassReport{std::string(row.name), false, row.absent(in)});
    }
    return out;
}

}  // namespace hm::renderer
