"""The HTTP edge: who sent a request, security headers, size limits before the body, the
login throttle, each route's gate, the built app, the API docs and schema, the loop watch."""
