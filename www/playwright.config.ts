import { defineConfig } from "@playwright/test";

// Browser tests against the built app (dist/, served by `vite preview`), in Debian's Chromium:
// a test tool's own browser download does not work on our machines.
export default defineConfig({
  testDir: "tests",
  // Two files at a time (the 2-core machines of CI: the suite takes 4.7 minutes instead of about
  // 7); each test's limit allows for sharing the machine with the other.
  timeout: 120_000,
  // Waiting assertions allow a page that loads its wasm slowly on a busy machine (the app's
  // first robot took over 5 s with two files and other work beside it).
  expect: { timeout: 15_000 },
  workers: 2,
  reporter: [["list"]],
  outputDir: "../test-results",
  use: {
    baseURL: "http://127.0.0.1:4173/",
    launchOptions: {
      executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
      args: [
        "--headless",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        // Composite pages on the CPU, as Chromium does on a machine without a GPU: compositing
        // through SwiftShader cost a core for every page that changed each frame (measured:
        // a page rewriting one line of text 60 times a second, 0.99 of a core; composited on
        // the CPU, 0.05). WebGL still draws through SwiftShader.
        "--disable-gpu-compositing",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--disable-quic",
      ],
    },
    viewport: { width: 1280, height: 800 },
  },
  webServer: [
    {
      command: "npx vite preview --config www/vite.config.mts --port 4173 --strictPort",
      cwd: "..",
      url: "http://127.0.0.1:4173/",
      reuseExistingServer: false,
      timeout: 60_000,
    },
    {
      // dist/ from a plain static server, under a sub-path, with no special headers.
      command: "node scripts/static-server.mjs dist /courses/robots/cosmo/ 4174",
      cwd: "..",
      url: "http://127.0.0.1:4174/courses/robots/cosmo/",
      reuseExistingServer: false,
      timeout: 60_000,
    },
  ],
});
