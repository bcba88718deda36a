// Starts `rastertoy lsp` for WGSL and GLSL files (docs/editors.md).
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("rastertoy").get("path") || "rastertoy";
  client = new LanguageClient(
    "rastertoy",
    "rastertoy",
    { command, args: ["lsp"] },
    {
      documentSelector: [
        { scheme: "file", language: "wgsl" },
        { scheme: "file", language: "glsl" },
      ],
    },
  );
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
