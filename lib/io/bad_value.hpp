// A value the library refuses for one named setting (exit status 2, a usage error): kept apart from the other
// error kinds so that only the code that refuses or renders one depends on it.
#pragma once
#include <functional>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/text.hpp"

namespace wh {

// A value the library refuses for one setting, named by its key ("spawn", "quickstep-iterations") and never by
// a program's flag: the program that took it from its command line renders the key as its flag (app::run_main),
// so the library need not know how, or whether, a setting is spelled on a command line. Exit status 2.
struct BadValue : UsageError {
  // "KEY: PROBLEM", rendered by a program as "--KEY: PROBLEM".
  BadValue(std::string k, std::string p) : BadValue(std::move(k), false, "", std::move(p)) {}
  // "KEY 'VALUE': PROBLEM", for a problem that is best shown with the value as given.
  BadValue(std::string k, std::string v, std::string p) : BadValue(std::move(k), true, std::move(v), std::move(p)) {}

  // Another setting named inside a problem ("needs " + ref("actions") + " FILE"): rendered like the key.
  static std::string ref(const std::string& key) { return kMark + key + kMark; }
  // The message with every setting (the key and each ref) named by `name`; what() names them by their keys.
  std::string render(const std::function<std::string(const std::string&)>& name) const {
    return compose(key, has_value, value, problem, name);
  }

  std::string key;      // the setting at fault, as the library names it (a settings table's or an options struct's)
  bool has_value;       // whether the message shows the value
  std::string value;    // the value as given
  std::string problem;  // what is wrong with it, settings inside marked by ref()

 private:
  static constexpr char kMark = '\x1f';  // brackets a ref: a character no setting name or message holds

  BadValue(std::string k, bool with_value, std::string v, std::string p)
      : UsageError(compose(k, with_value, v, p, [](const std::string& s) { return s; })),
        key(std::move(k)), has_value(with_value), value(std::move(v)), problem(std::move(p)) {}

  // Shared by what() and render(): one spelling of the message, the value shortened as every echoed value is.
  static std::string compose(const std::string& k, bool with_value, const std::string& v, const std::string& p,
                             const std::function<std::string(const std::string&)>& name) {
    std::string m = name(k) + (with_value ? " '" + shown(v) + "'" : "") + ": ";
    for (size_t i = 0; i < p.size();) {
      const size_t a = p.find(kMark, i), b = a == std::string::npos ? a : p.find(kMark, a + 1);
      if (b == std::string::npos) return m + p.substr(i);
      m += p.substr(i, a - i) + name(p.substr(a + 1, b - a - 1));
      i = b + 1;
    }
    return m;
  }
};

}  // namespace wh
