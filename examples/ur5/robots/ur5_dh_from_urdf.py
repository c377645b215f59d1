#!/usr/bin/env python3
"""The UR5 standard-DH spec with the URDF spec's inertias re-expressed in the DH frames.

usage: ur5_dh_from_urdf.py URDF_SPEC.toml THETA_OFFSETS OUT.toml (see README.md)"""
import math, tomllib, sys
def mm(a,b): return [[sum(a[i][k]*b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
def mv(a,v): return [sum(a[i][k]*v[k] for k in range(3)) for i in range(3)]
def tr(a): return [[a[j][i] for j in range(3)] for i in range(3)]
def rx(t): c,s=math.cos(t),math.sin(t); return [[1,0,0],[0,c,-s],[0,s,c]]
def ry(t): c,s=math.cos(t),math.sin(t); return [[c,0,s],[0,1,0],[-s,0,c]]
def rz(t): c,s=math.cos(t),math.sin(t); return [[c,-s,0],[s,c,0],[0,0,1]]
def rpy(r): return mm(mm(rz(r[2]),ry(r[1])),rx(r[0]))
def axang(a,t):
    x,y,z=a; c,s=math.cos(t),math.sin(t); C=1-c
    return [[C*x*x+c,C*x*y-s*z,C*x*z+s*y],[C*x*y+s*z,C*y*y+c,C*y*z-s*x],[C*x*z-s*y,C*y*z+s*x,C*z*z+c]]
def comp(A,B): return (mm(A[0],B[0]), [a+b for a,b in zip(mv(A[0],B[1]),A[1])])
def inv(A): Rt=tr(A[0]); return (Rt,[-x for x in mv(Rt,A[1])])
spec=tomllib.load(open(sys.argv[1],'rb'))
def urdf_frames(q):
    T=([[1,0,0],[0,1,0],[0,0,1]],[0,0,0]); out=[]
    for j,qi in zip(spec['joints'],q):
        o=j['origin']; T=comp(T,(rpy(o['rpy']),o['xyz'])); T=comp(T,(axang(j['axis'],qi),[0,0,0])); out.append(T)
    cp=spec['control_point']; tip=comp(out[-1],(rpy(cp['rpy']),cp['offset']))
    return out,tip
PI=math.pi
D=[0.089159,0,0,0.10915,0.09465,0.0823]; A=[0,-0.425,-0.39225,0,0,0]; AL=[PI/2,0,0,PI/2,-PI/2,0]
TH=[float(x) for x in sys.argv[2].split(',')]
def dh_frames(q):
    T=([[1,0,0],[0,1,0],[0,0,1]],[0,0,0]); out=[]
    for i in range(6):
        T=comp(T,(rz(TH[i]+q[i]),[0,0,0])); T=comp(T,(rx(0),[0,0,D[i]])); T=comp(T,(rx(AL[i]),[A[i],0,0])); out.append(T)
    return out
import random
random.seed(1)
for trial in range(3):
    q=[random.uniform(-3,3) for _ in range(6)] if trial else [0]*6
    u,tip=urdf_frames(q); d=dh_frames(q)
    # compare positions of the tip with DH frame 6 origin
    print('tip urdf',[round(x,6) for x in tip[1]],' dh6',[round(x,6) for x in d[5][1]])
    # constant transforms T_i = U_i^-1 D_i at this q
    for i in range(6):
        T=comp(inv(u[i]),d[i]); print(i,[[round(x,4) for x in r] for r in T[0]],[round(x,5) for x in T[1]])

def clean(x):
    for k in range(-8,9):
        if abs(x-k*PI/2)<1e-9: return k*PI/2
    return round(x,12)+0.0
u,tip=urdf_frames([0]*6); d=dh_frames([0]*6)
names=['shoulder_pan_joint','shoulder_lift_joint','elbow_joint','wrist_1_joint','wrist_2_joint','wrist_3_joint']
out=['''# The UR5 from its published standard DH table (Universal Robots: d1 = 0.089159,
# a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823,
# alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]), with theta1 = pi so that its base frame is the URDF's
# base_link (the URDF's "base" frame, which the DH table is written in, is base_link turned by
# pi about z). Masses, centres of mass and inertias are the UR5 URDF's (ur5_robot.urdf,
# example-robot-data, BSD-3), re-expressed in the DH frames (rounded to 12 decimals); the control
# point is the URDF's tool0. Test data: the same arm as the imported ur5.toml, written as a DH
# table, for the operation counts of both forms (the two agree to the URDF's truncated pi/2,
# 1.57079632679, about 5e-12).''','name = "ur5_dh"','dh = "standard"','gravity = [0.0, 0.0, -9.81]','']
for i,j in enumerate(spec['joints']):
    R,t=comp(inv(u[i]),d[i])
    L=j['link']; I=L.get('inertia',{})
    Iu=[[I.get('xx',0),I.get('xy',0),I.get('xz',0)],[I.get('xy',0),I.get('yy',0),I.get('yz',0)],[I.get('xz',0),I.get('yz',0),I.get('zz',0)]]
    com=mv(tr(R),[a-b for a,b in zip(L['com'],t)])
    Id=mm(mm(tr(R),Iu),R)
    c=lambda x: repr(clean(x))
    lim=j.get('limits',{})
    out+=['[[joints]]',f'name = "{names[i]}"','kind = "revolute"',f'a = {float(A[i])!r}',f'alpha = {float(AL[i])!r}',f'd = {float(D[i])!r}',f'theta = {TH[i]!r}']
    if lim:
        out.append('limits = { position = [%r, %r], velocity = %r, effort = %r }'%(lim['position'][0],lim['position'][1],lim['velocity'],lim['effort']))
    out+=['[joints.link]',f"mass = {L['mass']!r}",'com = [%s]'%', '.join(c(x) for x in com),
          'inertia = { xx = %s, yy = %s, zz = %s, xy = %s, xz = %s, yz = %s }'%(c(Id[0][0]),c(Id[1][1]),c(Id[2][2]),c(Id[0][1]),c(Id[0][2]),c(Id[1][2])),'']
R,t=comp(inv(d[5]),tip)
roll=math.atan2(R[2][1],R[2][2]); pitch=-math.asin(max(-1,min(1,R[2][0]))); yaw=math.atan2(R[1][0],R[0][0])
out+=['[control_point]','frame = "wrist_3_joint"','offset = [%s]'%', '.join(repr(clean(x)) for x in t),'rpy = [%s]'%', '.join(repr(clean(x)) for x in (roll,pitch,yaw)),'']
open(sys.argv[3],'w').write('\n'.join(out))
