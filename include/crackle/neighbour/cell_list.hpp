#pragma once
// Neighbour search policies. A policy lists candidate pairs (i < j, sorted) whose
// surfaces are closer than the Verlet skin; the model rebuilds the list only when some
// particle has moved more than half the skin since the last build.
#include "crackle/core/error.hpp"
#include "crackle/core/vector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <utility>
#include <vector>

namespace crackle {

using IndexPair = std::pair<std::uint32_t, std::uint32_t>;

template <class N, int D>
concept NeighbourSearch = requires(N& n, const std::vector<Vec<D>>& x, const std::vector<double>& r,
                                   std::vector<IndexPair>& out) {
    { N::finds_pairs } -> std::convertible_to<bool>;
    { n.skin(r) } -> std::convertible_to<double>;
    n.build(x, r, out);
};

namespace neighbour {

// No search: for compositions whose laws act only on explicit bonds.
struct None {
    static constexpr bool finds_pairs = false;
    double skin(const std::vector<double>& r) const {
        double rmin = r.empty() ? 0.0 : *std::min_element(r.begin(), r.end());
        return 0.5 * rmin;  // still used to decide when wall candidate lists are rebuilt
    }
    template <int D>
    void build(const std::vector<Vec<D>>&, const std::vector<double>&, std::vector<IndexPair>& out) const {
        out.clear();
    }
};

// Uniform grid of cells no smaller than the largest interaction range, with a Verlet skin.
struct CellList {
    static constexpr bool finds_pairs = true;
    double skin_fraction = 0.25;  // skin = this x the smallest radius, unless skin_length > 0
    double skin_length = 0.0;     // m

    double skin(const std::vector<double>& r) const {
        if (skin_length > 0.0) return skin_length;
        const double rmin = r.empty() ? 0.0 : *std::min_element(r.begin(), r.end());
        return skin_fraction * rmin;
    }

    template <int D>
    void build(const std::vector<Vec<D>>& x, const std::vector<double>& r, std::vector<IndexPair>& out) {
        out.clear();
        const std::size_t n = x.size();
        if (n < 2) return;
        const double s = skin(r);
        const double rmax = *std::max_element(r.begin(), r.end());
        const double cell = 2.0 * rmax + s;
        Vec<D> lo = x[0], hi = x[0];
        for (const auto& p : x) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
        std::array<long, D> dims{};
        long total = 1;
        for (int d = 0; d < D; ++d) {
            dims[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cell) + 1);
            total *= dims[d];
        }
        if (total > static_cast<long>(8 * n + 64))
            throw InvalidArgument(fmt::format("CellList: {} cells for {} particles: positions are spread far beyond "
                                              "the particle size (is a particle far away?)",
                                              total, n));
        auto cell_of = [&](const Vec<D>& p) {
            std::array<long, D> c{};
            for (int d = 0; d < D; ++d) c[d] = std::min(dims[d] - 1, static_cast<long>((p[d] - lo[d]) / cell));
            return c;
        };
        auto flat = [&](const std::array<long, D>& c) {
            long f = 0;
            for (int d = D - 1; d >= 0; --d) f = f * dims[d] + c[d];
            return f;
        };
        head_.assign(static_cast<std::size_t>(total) + 1, 0);
        order_.resize(n);
        for (std::size_t i = 0; i < n; ++i) ++head_[flat(cell_of(x[i])) + 1];
        for (long c = 0; c < total; ++c) head_[c + 1] += head_[c];
        fill_.assign(head_.begin(), head_.end() - 1);
        for (std::size_t i = 0; i < n; ++i) order_[fill_[flat(cell_of(x[i]))]++] = static_cast<std::uint32_t>(i);

        std::vector<std::uint32_t> mine;
        for (std::size_t i = 0; i < n; ++i) {
            const auto ci = cell_of(x[i]);
            mine.clear();
            std::array<long, D> lo_c{}, hi_c{};
            for (int d = 0; d < D; ++d) {
                lo_c[d] = std::max(0L, ci[d] - 1);
                hi_c[d] = std::min(dims[d] - 1, ci[d] + 1);
            }
            std::array<long, D> c = lo_c;
            while (true) {
                const long f = flat(c);
                for (std::uint32_t k = head_[f]; k < head_[f + 1]; ++k) {
                    const std::uint32_t j = order_[k];
                    if (j <= i) continue;
                    const double reach = r[i] + r[j] + s;
                    if ((x[j] - x[i]).squaredNorm() < reach * reach) mine.push_back(j);
                }
                int d = 0;
                while (d < D && ++c[d] > hi_c[d]) {
                    c[d] = lo_c[d];
                    ++d;
                }
                if (d == D) break;
            }
            std::sort(mine.begin(), mine.end());
            for (auto j : mine) out.emplace_back(static_cast<std::uint32_t>(i), j);
        }
    }

private:
    std::vector<std::uint32_t> head_, order_, fill_;
};

}  // namespace neighbour

static_assert(NeighbourSearch<neighbour::CellList, 2>);
static_assert(NeighbourSearch<neighbour::None, 2>);

}  // namespace crackle
