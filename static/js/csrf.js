/* Double-submit CSRF: same-origin non-GET fetches repeat the bds_csrf cookie in X-CSRF-Token.
   Loaded before every other script (base.html), so all of them use the patched fetch. */
(function () {
  "use strict";
  const SAFE = new Set(["GET", "HEAD", "OPTIONS"]);
  const originalFetch = window.fetch.bind(window);

  function csrfToken() {
    const match = document.cookie.match(/(?:^|;\s*)bds_csrf=([^;]*)/);
    return match ? decodeURIComponent(match[1]) : null;
  }

  window.fetch = function (input, init) {
    const request = input instanceof Request ? input : null;
    const method = ((init && init.method) || (request && request.method) || "GET").toUpperCase();
    const url = new URL(request ? request.url : String(input), window.location.href);
    const token = csrfToken();
    if (SAFE.has(method) || url.origin !== window.location.origin || token === null) {
      return originalFetch(input, init);
    }
    const headers = new Headers((init && init.headers) || (request && request.headers) || {});
    headers.set("X-CSRF-Token", token);
    return originalFetch(input, Object.assign({}, init, { headers: headers }));
  };
})();
