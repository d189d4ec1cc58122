#include "summary.hpp"

#include <sstream>

#include "scene_doc.hpp"

namespace app {

std::string summary_json(const SummaryFields& fields, const Scene& scene) {
  toml::table sum;
  for (const auto& field : fields) {
    const std::string& path = field.first;  // not a structured binding: clang 14 cannot capture one
    toml::table* t = &sum;
    size_t a = 0;
    for (size_t dot; (dot = path.find('.', a)) != std::string::npos; a = dot + 1) {
      const std::string key = path.substr(a, dot - a);
      if (!t->contains(key)) t->insert(key, toml::table{});
      t = (*t)[key].as_table();
    }
    std::visit([&](const auto& v) { t->insert_or_assign(path.substr(a), v); }, field.second);
  }
  if (scene.doc) sum.insert("scene", scene.doc->table);
  std::ostringstream os;
  os << toml::json_formatter(sum) << "\n";
  return os.str();
}

}  // namespace app
