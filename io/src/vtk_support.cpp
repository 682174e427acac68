#include "vtk_support.hpp"

#include "capsim/core/error.hpp"

#include <vtkDoubleArray.h>

#include <algorithm>

namespace capsim::io::detail {

void VtkMessages::Execute(vtkObject* /*caller*/, unsigned long event, void* data) {
    // VTK's text is "ERROR: In <source file>, line <n>\n<class> (<address>): <message>\n"; keep the message.
    std::string message = data != nullptr ? static_cast<const char*>(data) : "(no message)";
    if (const auto start = message.find("): "); start != std::string::npos) {
        message.erase(0, start + 3);
    }
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
        message.pop_back();
    }
    for (auto& c : message) {
        c = c == '\n' ? ' ' : c;
    }
    if (text.find(message) != std::string::npos) {
        return;
    }
    if (!text.empty()) {
        text += "; ";
    }
    text += event == vtkCommand::ErrorEvent ? "" : "(warning) ";
    text += message;
}

void VtkMessages::watch(vtkObject* object) {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
}

vtkSmartPointer<vtkDataArray> to_vtk_array(const FieldView& field) {
    auto array = vtkSmartPointer<vtkDoubleArray>::New();
    array->SetName(field.name.c_str());
    array->SetNumberOfComponents(field.components);
    array->SetNumberOfTuples(
        static_cast<vtkIdType>(field.values.size() / static_cast<std::size_t>(field.components)));
    std::copy(field.values.begin(), field.values.end(), array->GetPointer(0));
    return array;
}

std::vector<Field> from_vtk_arrays(vtkDataSetAttributes* attributes, const std::string& what) {
    std::vector<Field> fields;
    for (int a = 0; a < attributes->GetNumberOfArrays(); ++a) {
        vtkAbstractArray* abstract = attributes->GetAbstractArray(a);
        CAPSIM_VERIFY(abstract->GetName() != nullptr, what << " array " << a << " has no name");
        auto* array = vtkDataArray::SafeDownCast(abstract);
        CAPSIM_VERIFY(array != nullptr, what << " array '" << abstract->GetName() << "' is not numeric ("
                                             << abstract->GetClassName() << ")");
        Field field{array->GetName(), array->GetNumberOfComponents(), {}};
        const vtkIdType tuples = array->GetNumberOfTuples();
        field.values.resize(static_cast<std::size_t>(tuples) * static_cast<std::size_t>(field.components));
        for (vtkIdType t = 0; t < tuples; ++t) {
            array->GetTuple(t, field.values.data() + t * field.components);
        }
        fields.push_back(std::move(field));
    }
    return fields;
}

} // namespace capsim::io::detail
