// The app is served by maglev-gateway from its --web-root: relative asset paths, one bundle.
// MAGLEV_WEB_OUT (the CMake build sets it) puts the bundle in the build tree.
import { defineConfig } from 'vitest/config';

export default defineConfig({
  base: './',
  build: {
    outDir: process.env.MAGLEV_WEB_OUT ?? 'dist',
    emptyOutDir: true,
    chunkSizeWarningLimit: 1000,
  },
  test: { include: ['test/**/*.test.ts'], environment: 'node' },
});
