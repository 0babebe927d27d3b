// bodyspace artifacts: the artifact store's front (list, show, lineage, diff, tag, verify,
// export, gc, register, import).
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "io/artifact_store.h"
#include "io/error.h"
#include "io/json_flatten.h"
#include "io/stage.h"

namespace bodyspace::io {
namespace {
using nlohmann::json;

std::string Brief(const std::string& s, std::size_t width) {
  return s.size() <= width ? s : s.substr(0, width - 3) + "...";
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + v[i];
  return out;
}

// Options and metrics as "a.b[2].c" -> printable value, so two artifacts compare key by key.
std::map<std::string, std::string> FlattenForDiff(const json& j) {
  std::map<std::string, std::string> out;
  for (const auto& [key, leaf] : FlattenJson(j)) {
    out[key] = leaf.is_string() ? leaf.get<std::string>()
                                : (leaf.is_array() ? Brief(leaf.dump(), 60) : leaf.dump());
  }
  return out;
}

std::string Describe(const StoredArtifact& a) {
  std::ostringstream s;
  s << a.ShortId() << "  " << a.kind << "  " << a.created;
  if (!a.tags.empty()) s << "  [" << Join(a.tags, ", ") << "]";
  return s.str();
}

void PrintTree(const LineageNode& node, const std::string& indent, bool last, bool root) {
  std::string label;
  if (node.artifact) {
    label = Describe(*node.artifact);
  } else {
    label = "file " + node.path + " (" + node.sha256.substr(0, 12) + ", not in the store)";
  }
  if (!node.role.empty()) label = node.role + ": " + label;
  std::cout << (root ? "" : indent + (last ? "`-- " : "|-- ")) << label << "\n";
  const std::string next = root ? "" : indent + (last ? "    " : "|   ");
  for (std::size_t i = 0; i < node.children.size(); ++i) {
    PrintTree(node.children[i], next, i + 1 == node.children.size(), false);
  }
}

json ToJson(const StoredArtifact& a) {
  json files = json::array(), inputs = json::array();
  for (const auto& f : a.files) {
    files.push_back({{"name", f.name}, {"sha256", f.sha256}, {"bytes", f.bytes}});
  }
  for (const auto& in : a.inputs) {
    inputs.push_back({{"role", in.role}, {"path", in.path}, {"sha256", in.sha256}});
  }
  return {{"id", a.id},
          {"kind", a.kind},
          {"created", a.created},
          {"registered", a.registered},
          {"tags", a.tags},
          {"command_line", a.command_line},
          {"code_version", a.code_version},
          {"options", a.options},
          {"metrics", a.metrics},
          {"origin", a.origin},
          {"files", files},
          {"inputs", inputs}};
}

}  // namespace
}  // namespace bodyspace::io

int main(int argc, char** argv) {
  using namespace bodyspace;
  using namespace bodyspace::io;
  return StageMain(
      argc, argv, "artifacts",
      "the artifact store: list, show, lineage, diff, tag, verify, export, gc, register, import",
      [](CLI::App& app) -> std::function<int()> {
        app.require_subcommand(1);
        struct Args {
          std::string kind, ref, ref2, name, dir;
          std::vector<std::string> dirs;
          bool json = false, dry_run = false, descendants = false;
          double grace_min = 10.0;
        };
        auto args = std::make_shared<Args>();
        auto* list = app.add_subcommand("list", "registered artifacts, oldest first");
        list->add_option("--kind", args->kind, "only this kind (babble, body-model, ...)");
        list->add_flag("--json", args->json, "one JSON array");
        auto* show = app.add_subcommand("show", "one artifact: producer, options, metrics, files");
        show->add_option("ID", args->ref, "id, id prefix or tag")->required();
        show->add_flag("--json", args->json, "as JSON");
        auto* lineage = app.add_subcommand("lineage", "what an artifact was made from, as a tree");
        lineage->add_option("ID", args->ref, "id, id prefix or tag")->required();
        lineage->add_flag("--descendants", args->descendants, "what was made from it instead");
        auto* diff = app.add_subcommand("diff", "two artifacts' options and metrics side by side");
        diff->add_option("ID1", args->ref, "id, id prefix or tag")->required();
        diff->add_option("ID2", args->ref2, "id, id prefix or tag")->required();
        auto* tag = app.add_subcommand("tag", "name an artifact (e.g. tx90l-body@v3)");
        tag->add_option("ID", args->ref, "id, id prefix or tag")->required();
        tag->add_option("NAME", args->name, "the tag")->required();
        auto* untag = app.add_subcommand("untag", "remove a tag");
        untag->add_option("NAME", args->name, "the tag")->required();
        auto* verify =
            app.add_subcommand("verify", "re-hash every stored file; exit 1 on any problem");
        auto* exp = app.add_subcommand("export", "a self-contained copy with its lineage");
        exp->add_option("ID", args->ref, "id, id prefix or tag")->required();
        exp->add_option("DIR", args->dir, "new directory")->required();
        auto* gc = app.add_subcommand("gc", "remove artifacts no tag depends on");
        gc->add_flag("--dry-run", args->dry_run, "only say what would go");
        gc->add_option("--grace", args->grace_min,
                       "minutes an unnamed object is spared (a registration may be under way)")
            ->check(CLI::NonNegativeNumber);
        auto* reg = app.add_subcommand("register", "record existing artifact directories");
        reg->add_option("DIR", args->dirs, "artifact directories")->required();
        auto* imp = app.add_subcommand(
            "import", "merge other stores (other machines' jobs) into this one, with lineage");
        imp->add_option("STORE", args->dirs, "store directories (with registry.sqlite)")
            ->required();

        return [=, &app]() -> int {
          const std::filesystem::path root = SessionStore();
          Require(!root.empty(), "artifacts", "no store (--store none)");
          ArtifactStore store(root);
          if (app.got_subcommand(list)) {
            const auto all = store.List(args->kind);
            if (args->json) {
              json j = json::array();
              for (const auto& a : all) j.push_back(ToJson(a));
              std::cout << j.dump(2) << "\n";
              return 0;
            }
            std::printf("%-12s  %-11s  %-20s  %-18s  %s\n", "id", "kind", "created", "tags",
                        "command");
            for (const auto& a : all) {
              std::printf("%-12s  %-11s  %-20s  %-18s  %s\n", a.ShortId().c_str(), a.kind.c_str(),
                          a.created.c_str(), Brief(Join(a.tags, ","), 18).c_str(),
                          Brief(a.command_line, 70).c_str());
            }
            std::printf("%zu artifact(s) in %s\n", all.size(), root.c_str());
            return 0;
          }
          if (app.got_subcommand(show)) {
            const StoredArtifact a = store.Get(args->ref);
            if (args->json) {
              std::cout << ToJson(a).dump(2) << "\n";
              return 0;
            }
            std::cout << "id        " << a.id << "\nkind      " << a.kind << "\ncreated   "
                      << a.created << "\nregistered " << a.registered << "\ntags      "
                      << Join(a.tags, ", ") << "\ncommand   " << a.command_line << "\ncode      "
                      << a.code_version << "\norigin    " << a.origin << "\noptions   "
                      << a.options.dump() << "\nmetrics   " << a.metrics.dump(2) << "\ninputs\n";
            for (const auto& in : a.inputs) {
              std::cout << "  " << in.role << ": " << in.path << " (" << in.sha256.substr(0, 12)
                        << ")\n";
            }
            std::cout << "files\n";
            for (const auto& f : a.files) {
              std::cout << "  " << f.name << "  " << f.bytes << " B  " << f.sha256.substr(0, 12)
                        << "\n";
            }
            return 0;
          }
          if (app.got_subcommand(lineage)) {
            PrintTree(args->descendants ? store.Descendants(args->ref) : store.Ancestors(args->ref),
                      "", true, true);
            return 0;
          }
          if (app.got_subcommand(diff)) {
            const StoredArtifact a = store.Get(args->ref), b = store.Get(args->ref2);
            auto flat = [](const StoredArtifact& x) {
              return FlattenForDiff(json{{"kind", x.kind},
                                         {"options", x.options},
                                         {"metrics", x.metrics},
                                         {"code_version", x.code_version}});
            };
            std::map<std::string, std::string> fa = flat(a), fb = flat(b);
            std::set<std::string> keys;
            for (const auto& [k, v] : fa) keys.insert(k);
            for (const auto& [k, v] : fb) keys.insert(k);
            std::printf("  %-40s  %-24s  %-24s\n", "", a.ShortId().c_str(), b.ShortId().c_str());
            int changed = 0;
            for (const auto& k : keys) {
              const std::string va = fa.count(k) ? fa[k] : "-", vb = fb.count(k) ? fb[k] : "-";
              const bool same = va == vb;
              changed += same ? 0 : 1;
              std::printf("%c %-40s  %-24s  %-24s\n", same ? ' ' : '*', Brief(k, 40).c_str(),
                          Brief(va, 24).c_str(), Brief(vb, 24).c_str());
            }
            std::printf("%d of %zu values differ (*)\n", changed, keys.size());
            return 0;
          }
          if (app.got_subcommand(tag)) {
            store.Tag(args->ref, args->name);
            std::cout << args->name << " -> " << store.Get(args->name).ShortId() << "\n";
            return 0;
          }
          if (app.got_subcommand(untag)) {
            store.Untag(args->name);
            return 0;
          }
          if (app.got_subcommand(verify)) {
            const VerifyReport r = store.Verify();
            for (const auto& p : r.problems) {
              std::cout << p.artifact.substr(0, 12) << "  " << p.file << ": " << p.what << "\n";
            }
            std::cout << (r.Ok() ? "ok: " : "FAILED: ") << r.artifacts << " artifact(s), "
                      << r.objects << " object(s), " << r.bytes << " B checked, "
                      << r.problems.size() << " problem(s)\n";
            return r.Ok() ? 0 : 1;
          }
          if (app.got_subcommand(exp)) {
            store.Export(args->ref, args->dir);
            std::cout << "exported " << store.Get(args->ref).ShortId() << " to " << args->dir
                      << "\n";
            return 0;
          }
          if (app.got_subcommand(gc)) {
            const GcReport r = store.Gc(
                args->dry_run, std::chrono::seconds(static_cast<long>(args->grace_min * 60.0)));
            for (const auto& id : r.removed_artifacts) {
              std::cout << (args->dry_run ? "would remove " : "removed ") << id.substr(0, 12)
                        << "\n";
            }
            std::cout << r.removed_artifacts.size() << " artifact(s), " << r.removed_objects
                      << " object(s), " << r.freed_bytes << " B"
                      << (args->dry_run ? " would be freed\n" : " freed\n");
            return 0;
          }
          if (app.got_subcommand(imp)) {
            for (const auto& d : args->dirs) {
              const ImportReport r = store.Import(d);
              std::cout << "imported " << r.imported.size() << " of " << r.artifacts
                        << " artifact(s) from " << d << " (" << r.objects << " new object(s), "
                        << r.bytes << " B)";
              if (!r.tags_added.empty()) std::cout << "; tags " << Join(r.tags_added, ", ");
              std::cout << "\n";
              for (const auto& t : r.tags_kept) {
                std::cout << "kept tag " << t << ": " << d << " gives it another artifact\n";
              }
            }
            return 0;
          }
          for (const auto& d : args->dirs) {
            std::cout << store.Register(d).substr(0, 12) << "  " << d << "\n";
          }
          return 0;
        };
      });
}
