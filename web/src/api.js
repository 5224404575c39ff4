// The server's JSON API (apps/serve/server.h lists the routes). Every call throws an
// Error whose message is the server's JSON error message.
async function check(response) {
  if (response.ok) return response;
  let message = `HTTP ${response.status}`;
  try {
    const body = await response.json();
    if (body.error) message = body.error.message || body.error.status;
  } catch (_) { /* not JSON */ }
  const error = new Error(message);
  error.status = response.status;
  throw error;
}

export async function getJson(path) {
  return (await check(await fetch(path, { cache: 'no-store' }))).json();
}

export async function getBinary(path) {
  return (await check(await fetch(path, { cache: 'no-store' }))).arrayBuffer();
}

export async function post(path, body = {}) {
  const response = await fetch(path, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: typeof body === 'string' ? body : JSON.stringify(body),
  });
  return (await check(response)).json();
}

// Uploads a file with progress (0..1) of the bytes sent; resolves with the JSON answer.
export function upload(path, file, onProgress) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open('POST', path);
    // The server takes a mesh only as octet-stream (no form or simple request can send it).
    xhr.setRequestHeader('Content-Type', 'application/octet-stream');
    xhr.upload.onprogress = (e) => { if (e.lengthComputable) onProgress(e.loaded / e.total); };
    xhr.onload = () => {
      let body = null;
      try { body = JSON.parse(xhr.responseText); } catch (_) { /* not JSON */ }
      if (xhr.status >= 200 && xhr.status < 300) resolve(body);
      else reject(new Error(body && body.error ? body.error.message : `HTTP ${xhr.status}`));
    };
    xhr.onerror = () => reject(new Error('the upload failed (connection lost)'));
    xhr.send(file);
  });
}
