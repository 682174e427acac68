#include "capsim/replay/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace capsim::replay {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void accumulate(Difference& d, double got, double recorded, double& largest, Tolerance tol) {
    if (std::isnan(got) && std::isnan(recorded)) {
        return; // both undefined alike
    }
    const double diff = std::abs(got - recorded);
    if (!(diff <= d.max_abs)) { // NaN propagates as a difference
        d.max_abs = std::isnan(diff) ? std::numeric_limits<double>::infinity() : diff;
    }
    largest = std::max(largest, std::abs(recorded));
    if (!(diff <= tol.atol + tol.rtol * std::abs(recorded)) && !(got == recorded)) {
        d.beyond = true;
    }
}

} // namespace

std::vector<Difference> compare(const protocol::Message& got, const protocol::Message& recorded,
                                Tolerance tol) {
    std::vector<Difference> out;
    for (const protocol::Array& r : recorded.arrays()) {
        Difference d;
        d.name = r.name();
        if (!got.has_array(r.name())) {
            d.problem = "missing";
            d.beyond = true;
        } else if (const protocol::Array& g = got.array(r.name());
                   g.rows() != r.rows() || g.cols() != r.cols()) {
            d.problem = "shape " + std::to_string(g.rows()) + " x " + std::to_string(g.cols()) +
                        ", recorded " + std::to_string(r.rows()) + " x " + std::to_string(r.cols());
            d.beyond = true;
        } else {
            double largest = 0.0;
            for (std::size_t k = 0; k < r.size(); ++k) {
                const double a = g.dtype() == protocol::Dtype::int32 ? g.i32()[k] : g.f64()[k];
                const double b = r.dtype() == protocol::Dtype::int32 ? r.i32()[k] : r.f64()[k];
                accumulate(d, a, b, largest, tol);
            }
            d.max_rel = largest > 0 ? d.max_abs / largest
                                    : (d.max_abs > 0 ? std::numeric_limits<double>::infinity() : 0.0);
        }
        out.push_back(d);
    }
    for (const auto& [key, value] : recorded.attributes()) {
        const auto b = protocol::parse_number(value);
        if (!b || ends_with(key, "_seconds")) {
            continue;
        }
        Difference d;
        d.name = "@" + key;
        const auto a = got.has(key) ? protocol::parse_number(got.text(key)) : std::nullopt;
        if (!a) {
            d.problem = got.has(key) ? "not a number: '" + got.text(key) + "'" : "missing";
            d.beyond = true;
        } else {
            double largest = 0.0;
            accumulate(d, *a, *b, largest, tol);
            d.max_rel = largest > 0 ? d.max_abs / largest
                                    : (d.max_abs > 0 ? std::numeric_limits<double>::infinity() : 0.0);
        }
        out.push_back(d);
    }
    return out;
}

std::string describe(const std::vector<Difference>& differences) {
    std::string out;
    for (const Difference& d : differences) {
        char text[192];
        if (!d.problem.empty()) {
            std::snprintf(text, sizeof text, "%s %s", d.name.c_str(), d.problem.c_str());
        } else {
            std::snprintf(text, sizeof text, "%s abs %.3g rel %.3g", d.name.c_str(), d.max_abs, d.max_rel);
        }
        out += (out.empty() ? "" : "; ") + std::string(text) + (d.beyond ? " BEYOND" : "");
    }
    return out;
}

bool any_beyond(const std::vector<Difference>& differences) {
    return std::any_of(differences.begin(), differences.end(), [](const Difference& d) { return d.beyond; });
}

} // namespace capsim::replay
