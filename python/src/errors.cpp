// sdfcloth's typed C++ exceptions as Python exception classes, all deriving from sdfcloth.Error:
//   IoError          (Error, OSError)     a file could not be opened, read or written
//   FormatError      (Error, ValueError)  a file's contents are wrong (truncated, garbage, ...)
//   ValueError       (Error, ValueError)  a setting or argument is out of range
//   InterruptedError (Error)              a progress callback returned False
// The message is the library's, unchanged (it starts with the file or setting it is about).
#include "bindings.h"

#include <sdfcloth/util/errors.h>

namespace sdfcloth::python {

namespace {

PyObject* newException(py::module_& m, const char* name, const char* doc, py::tuple bases)
{
    const std::string qualified = std::string("sdfcloth.") + name;
    PyObject* cls = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
    if (!cls) throw py::error_already_set();
    m.add_object(name, py::handle(cls));
    return cls;
}

PyObject* gError = nullptr;
PyObject* gIoError = nullptr;
PyObject* gFormatError = nullptr;
PyObject* gValueError = nullptr;
PyObject* gInterruptedError = nullptr;

} // namespace

void bindErrors(py::module_& m)
{
    gError = newException(m, "Error", "Base of every error sdfcloth raises on purpose.",
                          py::make_tuple(py::handle(PyExc_Exception)));
    py::handle base(gError);
    gIoError = newException(m, "IoError", "A file could not be opened, read or written (an OSError).",
                            py::make_tuple(base, py::handle(PyExc_OSError)));
    gFormatError = newException(m, "FormatError",
                                "A file was read but its contents are wrong: truncated, garbage, unsupported, "
                                "no triangles, unknown scene key, wrong type (a ValueError).",
                                py::make_tuple(base, py::handle(PyExc_ValueError)));
    gValueError = newException(m, "ValueError",
                               "A setting or argument is out of range or inconsistent (a builtins.ValueError).",
                               py::make_tuple(base, py::handle(PyExc_ValueError)));
    gInterruptedError = newException(m, "InterruptedError",
                                     "Long work was stopped because its progress callback returned False.",
                                     py::make_tuple(base));

    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const sdfcloth::IoError& e) {
            PyErr_SetString(gIoError, e.what());
        } catch (const sdfcloth::FormatError& e) {
            PyErr_SetString(gFormatError, e.what());
        } catch (const sdfcloth::ValueError& e) {
            PyErr_SetString(gValueError, e.what());
        } catch (const sdfcloth::InterruptedError& e) {
            PyErr_SetString(gInterruptedError, e.what());
        } catch (const sdfcloth::Error& e) {
            PyErr_SetString(gError, e.what());
        }
    });
}

} // namespace sdfcloth::python
