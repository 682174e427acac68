#pragma once
// Shared pieces of the VTK back end: an observer that collects VTK's error and warning messages (so that
// they end up in a capsim::Error instead of on stderr), and conversions between capsim fields and VTK
// arrays.

#include "capsim/io/field.hpp"

#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDataSetAttributes.h>
#include <vtkSmartPointer.h>

#include <string>
#include <vector>

namespace capsim::io::detail {

/// Collects the text of the ErrorEvent and WarningEvent of the objects it observes. An object with an
/// observer for these events does not print them to VTK's output window.
class VtkMessages : public vtkCommand {
public:
    static VtkMessages* New() { return new VtkMessages; }
    void Execute(vtkObject* caller, unsigned long event, void* data) override;
    /// Observes the error and warning events of `object`.
    void watch(vtkObject* object);
    bool any() const { return !text.empty(); }

    std::string text;
};

/// A Float64 VTK array holding a copy of `field`.
vtkSmartPointer<vtkDataArray> to_vtk_array(const FieldView& field);

/// Copies every array of `attributes` into capsim fields, converting to double. Throws capsim::Error
/// naming `what` for an array without a name or one that is not numeric.
std::vector<Field> from_vtk_arrays(vtkDataSetAttributes* attributes, const std::string& what);

} // namespace capsim::io::detail
