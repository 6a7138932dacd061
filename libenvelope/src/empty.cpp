// Placeholder for an area of libenvelope that has no sources yet.
