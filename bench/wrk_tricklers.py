#!/usr/bin/env python3
"""wrk against probe-server (a benchmark, not a test): a cached GET of a stored probe and GET
/healthz, 64 connections for 10 s each, then the same while 200 more connections trickle their
headers a byte every 0.5 s. Needs wrk (apt-get install wrk) and a build (BUILD_DIR).
  bench/wrk_tricklers.py"""
import shutil, subprocess, socket, tempfile, time, json, urllib.request, threading, os, re, sys
root=os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
exe=os.path.join(root, os.environ.get('BUILD_DIR','build'), 'bin', 'probe-server')
def free():
    s=socket.socket(); s.bind(('127.0.0.1',0)); p=s.getsockname()[1]; s.close(); return p
port=free()
cache=tempfile.mkdtemp(prefix='probe-wrk-')
p=subprocess.Popen([exe,'--port',str(port),'--cache-dir',cache,'--renderer','none','--max-connections-per-ip','1000'],stdout=subprocess.DEVNULL,stderr=subprocess.DEVNULL)
time.sleep(1)
body=open(os.path.join(root,'web','probes','venice_sunset.hdr'),'rb').read()
r=urllib.request.Request(f'http://127.0.0.1:{port}/v1/probes',data=body,headers={'Content-Type':'application/octet-stream'})
pid=json.load(urllib.request.urlopen(r))['id']
def wrk(path):
    out=subprocess.run(['wrk','-t2','-c64','-d10s','--latency',f'http://127.0.0.1:{port}{path}'],capture_output=True,text=True).stdout
    rps=re.search(r'Requests/sec:\s+([\d.]+)',out).group(1); p99=re.search(r'^\s+99%\s+(\S+)',out,re.M).group(1); p50=re.search(r'^\s+50%\s+(\S+)',out,re.M).group(1)
    non2xx=re.search(r'Non-2xx or 3xx responses: (\d+)',out); errs=re.search(r'Socket errors: (.*)',out)
    return rps,p50,p99,(non2xx.group(1) if non2xx else '0'),(errs.group(1) if errs else 'none')
rows=[]
rows.append(('GET cached probe, 64 connections',)+wrk(f'/v1/probes/{pid}'))
rows.append(('GET /healthz, 64 connections',)+wrk('/healthz'))
# 200 tricklers: headers a byte every 0.5 s
stop=False
socks=[]
for i in range(200):
    s=socket.create_connection(('127.0.0.1',port)); socks.append(s)
def trickle():
    msg=b'GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: '+b'z'*1000
    i=0
    while not stop:
        for s in socks:
            try: s.send(msg[i%len(msg):i%len(msg)+1])
            except OSError: pass
        i+=1; time.sleep(0.5)
t=threading.Thread(target=trickle); t.start(); time.sleep(1)
rows.append(('GET cached probe, 64 connections + 200 tricklers',)+wrk(f'/v1/probes/{pid}'))
rows.append(('GET /healthz, 64 connections + 200 tricklers',)+wrk('/healthz'))
stop=True; t.join()
p.terminate(); p.wait(); shutil.rmtree(cache, ignore_errors=True)
print('| case | requests/s | p50 | p99 | non-2xx | socket errors |'); print('|---|---:|---:|---:|---:|---|')
for r in rows: print('| '+' | '.join(r)+' |')
