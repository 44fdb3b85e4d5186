# transport tests
