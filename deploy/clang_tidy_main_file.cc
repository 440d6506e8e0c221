// A Clang plugin for deploy/clang_tidy.sh: clang-tidy 14 (`--load`) walks
// only the top-level declarations written in the main file, not the whole
// translation unit. clang-tidy reports findings in the main file only
// (.clang-tidy sets no HeaderFilterRegex), yet its matchers visit every
// declaration and template instantiation of the headers too (Abseil, gRPC,
// protobuf, the standard library): most of a file's time went there, for
// findings that were then dropped. HeaderFilterRegex filters reports, not
// the walk; the AST's traversal scope (what clangd sets for the same reason)
// limits the walk.
//
// The plugin runs before clang-tidy's own consumer (AddBeforeMainAction) and
// sets the scope once the translation unit is parsed. Code of the main file
// is walked as before, templates of the main file with their instantiations;
// what a header declares is seen only where main-file code uses it.
#include <memory>
#include <string>
#include <vector>

#include "clang/AST/ASTConsumer.h"
#include "clang/AST/ASTContext.h"
#include "clang/AST/Decl.h"
#include "clang/Basic/SourceManager.h"
#include "clang/Frontend/CompilerInstance.h"
#include "clang/Frontend/FrontendAction.h"
#include "clang/Frontend/FrontendPluginRegistry.h"

namespace {

class MainFileScope : public clang::ASTConsumer {
 public:
  void HandleTranslationUnit(clang::ASTContext& context) override {
    const clang::SourceManager& sources = context.getSourceManager();
    const clang::FileID main_file = sources.getMainFileID();
    std::vector<clang::Decl*> scope;
    for (clang::Decl* decl : context.getTranslationUnitDecl()->decls()) {
      // The expansion location: a declaration a header's macro writes into
      // the main file (ABSL_FLAG, TEST) belongs to the main file.
      const clang::SourceLocation where = sources.getExpansionLoc(decl->getBeginLoc());
      if (where.isValid() && sources.getFileID(where) == main_file) scope.push_back(decl);
    }
    context.setTraversalScope(scope);
  }
};

class MainFileScopeAction : public clang::PluginASTAction {
 protected:
  std::unique_ptr<clang::ASTConsumer> CreateASTConsumer(clang::CompilerInstance&,
                                                        llvm::StringRef) override {
    return std::make_unique<MainFileScope>();
  }
  bool ParseArgs(const clang::CompilerInstance&, const std::vector<std::string>&) override {
    return true;
  }
  ActionType getActionType() override { return AddBeforeMainAction; }
};

const clang::FrontendPluginRegistry::Add<MainFileScopeAction> kRegistered(
    "locus-main-file-scope", "clang-tidy walks only the main file's declarations");

}  // namespace
