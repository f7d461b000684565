// A static file server for the playground, on 127.0.0.1 only. Usage: node web/serve.mjs DIR PORT
// (PORT 0: any free port). Prints the URL once listening. Imported by the page test as well.
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';

const types = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.json': 'application/json', '.wasm': 'application/wasm',
  '.toml': 'text/plain; charset=utf-8', '.png': 'image/png',
};

export function serve(root, port) {
  const base = path.resolve(root);
  const server = http.createServer((request, response) => {
    const url = decodeURIComponent(new URL(request.url, 'http://localhost').pathname);
    const file = path.resolve(base, '.' + (url.endsWith('/') ? url + 'index.html' : url));
    if (url === '/favicon.ico') { response.writeHead(204); response.end(); return; }
    // Nothing outside the folder, whatever the URL says.
    if (file !== base && !file.startsWith(base + path.sep)) {
      response.writeHead(403); response.end(); return;
    }
    fs.readFile(file, (error, data) => {
      if (error) { response.writeHead(404); response.end(); return; }
      response.writeHead(200, { 'Content-Type': types[path.extname(file)] ?? 'application/octet-stream' });
      response.end(data);
    });
  });
  return new Promise((resolve) => server.listen(port, '127.0.0.1', () => resolve(server)));
}

if (process.argv[1] && path.resolve(process.argv[1]) === path.resolve(new URL(import.meta.url).pathname)) {
  const [root, port] = process.argv.slice(2);
  const server = await serve(root ?? 'build/web', Number(port ?? 8731));
  console.log(`anemone playground: http://127.0.0.1:${server.address().port}/`);
}
