"""cellwall.fe"""
