import { defineConfig } from "vite";

// A static app: relative asset paths so dist/ works from any static host under any path.
export default defineConfig({
  root: import.meta.dirname,
  base: "./",
  publicDir: "public",
  build: {
    outDir: "../dist",
    emptyOutDir: true,
    target: "es2022",
    chunkSizeWarningLimit: 800,
    // The shipped results files (`?url` imports) are fetched, and the pages' CSP lets them
    // connect to 'self' only: a small one inlined as a data: URL would be refused.
    assetsInlineLimit: (file) => (file.endsWith(".json") ? false : undefined),
    // The app, the teaching demos, the results, the method (docs/method.md), and the benchmark
    // page (scripts/bench-browser.mjs).
    rollupOptions: { input: { main: "index.html", demos: "demos.html", results: "results.html", method: "method.html", bench: "bench.html" } },
  },
  worker: { format: "es" },
  server: { host: "127.0.0.1", port: 5173, strictPort: false },
  preview: { host: "127.0.0.1", port: 4173 },
});
