-- Opens the current buffer's shader with `rastertoy lsp` as Neovim's language server,
-- waits for its diagnostics, prints them (file:line:col: message, as Neovim holds them)
-- and quits: what an editor shows, checked without a screen. Neovim 0.7 or later:
--   nvim --headless -u NONE -c "luafile scripts/nvim-lsp.lua" path/to/shader.wgsl
local bin = os.getenv("RASTERTOY") or "rastertoy"
local buf = vim.api.nvim_get_current_buf()
local client = vim.lsp.start_client({
  name = "rastertoy",
  cmd = { bin, "lsp" },
  root_dir = vim.fn.getcwd(),
})
if not client then
  io.stderr:write("could not start " .. bin .. " lsp\n")
  vim.cmd("cquit 2")
end
vim.lsp.buf_attach_client(buf, client)
-- the diagnostics of every buffer, once the server published some for this one
local done = vim.wait(60000, function()
  for _, bufnr in ipairs(vim.api.nvim_list_bufs()) do
    if #vim.diagnostic.get(bufnr) > 0 then
      return true
    end
  end
  return false
end, 100)
local count = 0
for _, d in ipairs(vim.diagnostic.get()) do
  local name = vim.api.nvim_buf_get_name(d.bufnr)
  print(string.format("%s:%d:%d: %s", name, d.lnum + 1, d.col + 1, d.message:gsub("\n.*", "")))
  count = count + 1
end
if not done then
  print("no diagnostics within 60 s")
end
-- shutdown, then exit: the server ends with status 0
vim.lsp.stop_client(client)
vim.wait(5000, function()
  return vim.lsp.client_is_stopped(client)
end, 50)
vim.cmd(count > 0 and "qall!" or "cquit 1")
