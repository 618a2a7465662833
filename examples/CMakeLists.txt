# examples/: small programs a new user copies.
