# Publishes the browser demo (web/dist/) to GitHub Pages. A thin wrapper: the same web/setup.sh and
# web/build.sh that CI (.ci/run) runs and tests; nothing here builds differently.
name: Publish the browser demo
on:
  push:
    branches: [main]
  workflow_dispatch:
permissions:
  contents: read
  pages: write
  id-token: write
concurrency:
  group: pages
  cancel-in-progress: true
jobs:
  build:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - name: Rust 1.95
        run: rustup toolchain install 1.95 --profile minimal && rustup default 1.95
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            ~/.cache/empowernav-tools
            target
          key: web-${{ hashFiles('Cargo.lock') }}
      - name: Tools (wasm32 target, wasm-bindgen-cli, brotli)
        run: web/setup.sh && sudo apt-get update -qq && sudo apt-get install -y -qq brotli
      - name: Build web/dist/
        run: web/build.sh
      - uses: actions/upload-pages-artifact@v3
        with:
          path: web/dist
  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
