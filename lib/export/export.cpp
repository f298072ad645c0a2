// --export: the format by extension, the file written atomically (io::write_file).
#include "export/export.hpp"

#include <filesystem>

#include "export/c_writer.hpp"
#include "export/onnx_writer.hpp"
#include "io/bad_value.hpp"
#include "io/output_file.hpp"

namespace wh::exporter {

Format format_of(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string ext = p.extension().string();
  if (p.stem().empty() || p.stem() == "." || (ext != ".onnx" && ext != ".c"))
    throw BadValue("export", path, "expected FILE.onnx (an ONNX model) or FILE.c (one C99 source file)");
  return ext == ".onnx" ? Format::onnx : Format::c;
}

void write_model(const Model& m, const std::string& path, const std::string& producer) {
  const Format f = format_of(path);
  const std::string bytes = f == Format::onnx
                                ? onnx_model(m, producer)
                                : c_source(m, c_identifier(std::filesystem::path(path).stem().string()), producer);
  io::write_file(path, bytes);
}

}  // namespace wh::exporter
