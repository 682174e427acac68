#include "capsim/io/pvd.hpp"

#include "atomic_file.hpp"
#include "vtk_support.hpp"

#include "capsim/core/error.hpp"

#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace capsim::io {

namespace {

std::string xml_escaped(const std::string& text) {
    std::string out;
    for (const char c : text) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

std::string full_precision(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", value);
    return text;
}

/// The number in `text`, which must be nothing but a number.
double parse_number(const char* text, const std::string& what) {
    CAPSIM_VERIFY(text != nullptr, what << " is missing");
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text, &end);
    CAPSIM_VERIFY(end != text && *end == '\0' && errno == 0, what << " = '" << text << "' is not a number");
    return value;
}

} // namespace

PvdSeries::PvdSeries(std::string path, std::optional<double> keep_entries_up_to)
    : path_(std::move(path)) {
    if (keep_entries_up_to && std::filesystem::exists(path_)) {
        for (auto& entry : read_pvd(path_)) {
            if (entry.time <= *keep_entries_up_to) {
                entries_.push_back(std::move(entry));
            }
        }
    }
    write();
}

void PvdSeries::add(double time, const std::string& relative_dataset_path, int part) {
    CAPSIM_VERIFY(std::isfinite(time), "time " << time << " of '" << relative_dataset_path << "' in '"
                                               << path_ << "' is not finite");
    CAPSIM_VERIFY(entries_.empty() || time >= entries_.back().time,
                  "time " << time << " of '" << relative_dataset_path << "' in '" << path_
                          << "' comes before the last entry's time " << entries_.back().time);
    CAPSIM_VERIFY(part >= 0, "part " << part << " of '" << relative_dataset_path << "' in '" << path_
                                     << "' is negative");
    const auto folder = std::filesystem::path(path_).parent_path();
    CAPSIM_VERIFY(std::filesystem::is_regular_file(folder / relative_dataset_path),
                  "dataset '" << relative_dataset_path << "' added to '" << path_
                              << "' does not exist (looked for '" << (folder / relative_dataset_path).string()
                              << "'): write the dataset before adding it");
    entries_.push_back({time, part, relative_dataset_path});
    write();
}

void PvdSeries::write() const {
    std::string xml = "<?xml version=\"1.0\"?>\n"
                      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                      "  <Collection>\n";
    for (const auto& entry : entries_) {
        xml += "    <DataSet timestep=\"" + full_precision(entry.time) + "\" group=\"\" part=\"" +
               std::to_string(entry.part) + "\" file=\"" + xml_escaped(entry.file) + "\"/>\n";
    }
    xml += "  </Collection>\n</VTKFile>\n";
    detail::write_file_atomically(path_, xml);
}

std::vector<PvdEntry> read_pvd(const std::string& path) {
    detail::verify_file_exists(path, "ParaView collection");
    vtkNew<detail::VtkMessages> messages;
    vtkNew<vtkXMLDataParser> parser;
    messages->watch(parser);
    parser->SetFileName(path.c_str());
    const int parsed = parser->Parse();
    const std::string where = "ParaView collection '" + path + "'";
    CAPSIM_VERIFY(parsed == 1 && !messages->any(),
                  "cannot parse " << where << ": " << (messages->any() ? messages->text : "not XML"));
    vtkXMLDataElement* root = parser->GetRootElement();
    CAPSIM_VERIFY(root != nullptr && std::string(root->GetName()) == "VTKFile" &&
                      root->GetAttribute("type") != nullptr &&
                      std::string(root->GetAttribute("type")) == "Collection",
                  where << " is not a <VTKFile type=\"Collection\">");
    vtkXMLDataElement* collection = root->FindNestedElementWithName("Collection");
    CAPSIM_VERIFY(collection != nullptr, where << " has no <Collection> element");

    std::vector<PvdEntry> entries;
    for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
        vtkXMLDataElement* element = collection->GetNestedElement(i);
        if (std::string(element->GetName()) != "DataSet") {
            continue;
        }
        const std::string what = "<DataSet> " + std::to_string(i) + " of " + where;
        PvdEntry entry;
        entry.time = parse_number(element->GetAttribute("timestep"), "timestep of " + what);
        if (const char* part = element->GetAttribute("part")) {
            const double number = parse_number(part, "part of " + what);
            CAPSIM_VERIFY(number >= 0 && number <= 1e6 && number == std::floor(number),
                          "part of " << what << " = '" << part << "' is not a part number (0, 1, ...)");
            entry.part = static_cast<int>(number);
        }
        const char* file = element->GetAttribute("file");
        CAPSIM_VERIFY(file != nullptr && *file != '\0', what << " has no file");
        entry.file = file;
        entries.push_back(std::move(entry));
    }
    return entries;
}

} // namespace capsim::io
