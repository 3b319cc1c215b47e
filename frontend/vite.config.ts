import react from "@vitejs/plugin-react";
import { defineConfig } from "vitest/config";

// The server serves dist/ at "/"; during `npm run dev` the API is proxied to a running server.
export default defineConfig({
  plugins: [react()],
  build: { outDir: "dist", emptyOutDir: true, sourcemap: false, chunkSizeWarningLimit: 500 },
  server: { proxy: { "/api": "http://127.0.0.1:8000" } },
  test: {
    include: ["../tests/frontend/**/*.test.ts"],
    environment: "node",
  },
});
